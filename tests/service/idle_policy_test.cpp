// SPDX-License-Identifier: LGPL-2.1-or-later
// The idle policy on a real sd-event loop: its timers run for real; the
// test plays the daemon behind the hooks (who uses the sensor, what it
// reads, what turning it off and on does).
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <gtest/gtest.h>
#include <systemd/sd-event.h>

#include "base/sd_ptr.h"
#include "service/idle_policy.h"

namespace accel {
namespace {

constexpr uint64_t kIdleUs = 50'000;
// Only a bound on a test that hangs: no verdict depends on it.
constexpr uint64_t kGiveUpUs = 10'000'000;

uint64_t monotonicUs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return uint64_t(ts.tv_sec) * 1'000'000 + uint64_t(ts.tv_nsec) / 1000;
}

class IdlePolicyTest : public ::testing::Test {
protected:
    IdlePolicyTest() {
        sd_event* event = nullptr;
        EXPECT_GE(sd_event_new(&event), 0);
        event_.reset(event);
        config_.idleTimeoutUs = kIdleUs;
        reading_.seq = 42;
    }
    ~IdlePolicyTest() override {
        policy_.reset();
        timers_.clear();
    }

    void startPolicy(IdlePolicy::Limits limits = {}) {
        policy_ = std::make_unique<IdlePolicy>(
            event_.get(), config_,
            IdlePolicy::Hooks{
                [this] { return inUse_; },
                [this] { return streaming_ ? std::optional<Reading>(reading_) : std::nullopt; },
                [this] {
                    ++sleeps_;
                    sleptAtUs_ = monotonicUs();
                    streaming_ = false;
                },
                [this] {
                    ++wakes_;
                    if (onWake_)
                        onWake_();
                },
            },
            limits);
        ASSERT_TRUE(policy_->start());
    }

    // The loop's time, as the policy reads it.
    uint64_t loopNowUs() {
        uint64_t now = 0;
        sd_event_now(event_.get(), CLOCK_MONOTONIC, &now);
        return now;
    }

    // Runs `body` on the loop `delayUs` from the loop's now, before any
    // other event due by then (a higher priority than the policy's timers).
    void onLoopAfter(uint64_t delayUs, std::function<void()> body) {
        auto owned = std::make_unique<std::function<void()>>(std::move(body));
        sd_event_source* source = nullptr;
        ASSERT_GE(sd_event_add_time(
                      event_.get(), &source, CLOCK_MONOTONIC, loopNowUs() + delayUs, 1,
                      [](sd_event_source*, uint64_t, void* userdata) {
                          (*static_cast<std::function<void()>*>(userdata))();
                          return 0;
                      },
                      owned.get()),
                  0);
        sd_event_source_set_priority(source, SD_EVENT_PRIORITY_IMPORTANT);
        timers_.emplace_back(source);
        bodies_.push_back(std::move(owned));
    }

    // The sensor's first sample `delayUs` after it was woken: what the
    // daemon does once its source delivers.
    void sensorStartsAfter(uint64_t delayUs) {
        onWake_ = [this, delayUs] {
            onLoopAfter(delayUs, [this] {
                streaming_ = true;
                policy_->answerReadings();
            });
        };
    }

    bool runUntil(const std::function<bool()>& done) {
        const uint64_t end = monotonicUs() + kGiveUpUs;
        while (!done() && monotonicUs() < end)
            EXPECT_GE(sd_event_run(event_.get(), 10'000), 0);
        return done();
    }

    void runFor(uint64_t us) {
        const uint64_t end = monotonicUs() + us;
        while (monotonicUs() < end)
            EXPECT_GE(sd_event_run(event_.get(), 10'000), 0);
    }

    void goIdle() {
        ASSERT_TRUE(runUntil([&] { return sleeps_ == 1; }));
        ASSERT_TRUE(policy_->idle());
    }

    // A GetReading whose answer lands in answers_.
    void getReading() {
        policy_->requestReading([this](std::optional<Reading> reading) {
            answers_.push_back(reading);
            answeredAtUs_ = monotonicUs();
        });
    }

    SdEventPtr event_;
    DaemonConfig config_;
    std::unique_ptr<IdlePolicy> policy_;
    bool inUse_ = false;
    bool streaming_ = false;
    Reading reading_;
    std::function<void()> onWake_;
    int sleeps_ = 0;
    int wakes_ = 0;
    uint64_t sleptAtUs_ = 0;
    uint64_t answeredAtUs_ = 0;
    std::vector<std::optional<Reading>> answers_;
    std::vector<std::unique_ptr<std::function<void()>>> bodies_;
    std::vector<SdEventSourcePtr> timers_;
};

TEST_F(IdlePolicyTest, TurnsTheSensorOffOnceNobodyUsedItForTheIdleTime) {
    const uint64_t started = loopNowUs();
    startPolicy();
    EXPECT_FALSE(policy_->idle());
    goIdle();
    EXPECT_GE(sleptAtUs_ - started, kIdleUs);
    // Off, and it stays off: nothing wakes it but a use.
    runFor(3 * kIdleUs);
    EXPECT_EQ(sleeps_, 1);
    EXPECT_EQ(wakes_, 0);
}

TEST_F(IdlePolicyTest, AUseKeepsItOnAndTheIdleTimeStartsWhenItEnds) {
    inUse_ = true;
    startPolicy();
    runFor(3 * kIdleUs);
    EXPECT_EQ(sleeps_, 0);
    // The policy learns of the use's end from update(), not by asking.
    inUse_ = false;
    runFor(3 * kIdleUs);
    EXPECT_EQ(sleeps_, 0);
    const uint64_t ended = loopNowUs();
    policy_->update();
    goIdle();
    EXPECT_GE(sleptAtUs_ - ended, kIdleUs);
}

TEST_F(IdlePolicyTest, AUseWakesItAndKeepsItOn) {
    startPolicy();
    goIdle();
    inUse_ = true;
    policy_->update();
    EXPECT_EQ(wakes_, 1);
    EXPECT_FALSE(policy_->idle());
    runFor(3 * kIdleUs);
    EXPECT_EQ(sleeps_, 1);
}

TEST_F(IdlePolicyTest, AGetReadingWhileIdleWakesItAndGetsTheFirstSample) {
    sensorStartsAfter(20'000);
    startPolicy();
    goIdle();
    const uint64_t requested = loopNowUs();
    getReading();
    EXPECT_EQ(wakes_, 1);
    EXPECT_FALSE(policy_->idle());
    EXPECT_TRUE(answers_.empty()); // not before the sensor delivers
    ASSERT_TRUE(runUntil([&] { return !answers_.empty(); }));
    ASSERT_EQ(answers_.size(), 1u);
    ASSERT_TRUE(answers_[0]);
    EXPECT_EQ(answers_[0]->seq, 42u);
    // The GetReading was a use: off again once nobody came for the idle time.
    ASSERT_TRUE(runUntil([&] { return sleeps_ == 2; }));
    EXPECT_GE(sleptAtUs_ - requested, kIdleUs);
}

TEST_F(IdlePolicyTest, AGetReadingWhileStreamingIsAnsweredAtOnceAndStartsTheIdleTimeAgain) {
    streaming_ = true;
    inUse_ = true;
    startPolicy();
    inUse_ = false;
    const uint64_t lastUse = loopNowUs();
    policy_->update();
    // Half-way through the idle time, before the idle timer whatever the
    // machine's speed (the test's timer goes first).
    uint64_t requested = 0;
    onLoopAfter(kIdleUs / 2, [&] {
        EXPECT_EQ(sleeps_, 0);
        requested = loopNowUs();
        getReading();
        ASSERT_EQ(answers_.size(), 1u);
        EXPECT_TRUE(answers_[0]);
    });
    goIdle();
    ASSERT_NE(requested, 0u);
    EXPECT_GE(sleptAtUs_ - requested, kIdleUs);
    EXPECT_GE(sleptAtUs_ - lastUse, kIdleUs + kIdleUs / 2);
    EXPECT_EQ(wakes_, 0);
}

TEST_F(IdlePolicyTest, AGetReadingWithoutASensorWhileOnGetsNothingAtOnce) {
    startPolicy(); // on, and streaming_ false: no device
    getReading();
    ASSERT_EQ(answers_.size(), 1u);
    EXPECT_FALSE(answers_[0]);
    EXPECT_EQ(wakes_, 0);
}

TEST_F(IdlePolicyTest, ASensorThatDoesNotStartLeavesAGetReadingNothingAfterTheTimeout) {
    startPolicy(IdlePolicy::Limits{.readingTimeoutUs = 100'000});
    goIdle();
    const uint64_t requested = loopNowUs();
    getReading(); // onWake_ unset: woken, it never delivers
    EXPECT_EQ(wakes_, 1);
    ASSERT_TRUE(runUntil([&] { return !answers_.empty(); }));
    ASSERT_EQ(answers_.size(), 1u);
    EXPECT_FALSE(answers_[0]);
    EXPECT_GE(answeredAtUs_ - requested, 100'000u);
    // Nobody uses it: off again after the idle time.
    ASSERT_TRUE(runUntil([&] { return sleeps_ == 2; }));
}

TEST_F(IdlePolicyTest, AnOpenFailureDuringTheWakeUpAnswersNothingAtOnce) {
    // The daemon's source fails to open inside start(), and says so at once.
    onWake_ = [this] { policy_->answerReadings(); };
    startPolicy();
    goIdle();
    getReading();
    ASSERT_EQ(answers_.size(), 1u);
    EXPECT_FALSE(answers_[0]);
    EXPECT_FALSE(policy_->idle());
}

TEST_F(IdlePolicyTest, GetReadingsOverTheLimitAreAnsweredNothingAtOnce) {
    sensorStartsAfter(20'000);
    startPolicy(IdlePolicy::Limits{.maxReadingWaiters = 2});
    goIdle();
    getReading();
    getReading();
    EXPECT_TRUE(answers_.empty());
    getReading();
    ASSERT_EQ(answers_.size(), 1u);
    EXPECT_FALSE(answers_[0]);
    EXPECT_EQ(wakes_, 1);
    ASSERT_TRUE(runUntil([&] { return answers_.size() == 3; }));
    EXPECT_TRUE(answers_[1]);
    EXPECT_TRUE(answers_[2]);
}

TEST_F(IdlePolicyTest, AnIdleTimeoutOfZeroWakesItAndKeepsItOn) {
    startPolicy();
    goIdle();
    config_.idleTimeoutUs = 0; // a reload
    policy_->update();
    EXPECT_EQ(wakes_, 1);
    EXPECT_FALSE(policy_->idle());
    runFor(3 * kIdleUs);
    EXPECT_EQ(sleeps_, 1);
}

TEST_F(IdlePolicyTest, StopDropsTheWaitingGetReadingsUnansweredAndEndsTheTimers) {
    startPolicy();
    goIdle();
    auto token = std::make_shared<int>(0);
    policy_->requestReading(
        [this, token](std::optional<Reading> reading) { answers_.push_back(reading); });
    EXPECT_EQ(token.use_count(), 2);
    policy_->stop();
    EXPECT_EQ(token.use_count(), 1); // dropped, not answered
    policy_->update();
    runFor(3 * kIdleUs);
    EXPECT_TRUE(answers_.empty());
    EXPECT_EQ(sleeps_, 1);
    EXPECT_EQ(wakes_, 1);
}

} // namespace
} // namespace accel
