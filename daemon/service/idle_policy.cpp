// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/idle_policy.h"

#include <cstring>

#include <fmt/core.h>

#include "base/guard_callback.h"

namespace accel {

IdlePolicy::IdlePolicy(sd_event* event, const DaemonConfig& config, Hooks hooks, Limits limits)
    : event_(event), config_(config), hooks_(std::move(hooks)), limits_(limits) {
}

Result<void> IdlePolicy::start() {
    // Off until nobody used the sensor for idle-timeout.
    sd_event_source* idle = nullptr;
    int r = sd_event_add_time(event_, &idle, CLOCK_MONOTONIC, 0, 100'000, &IdlePolicy::onIdleTimer,
                              this);
    if (r < 0)
        return fail(r, fmt::format("Failed to add the idle timer: {}", strerror(-r)));
    idleTimer_.reset(idle);
    sd_event_source_set_enabled(idle, SD_EVENT_OFF);
    sd_event_source* wait = nullptr;
    r = sd_event_add_time(event_, &wait, CLOCK_MONOTONIC, 0, 10'000, &IdlePolicy::onReadingTimeout,
                          this);
    if (r < 0)
        return fail(r, fmt::format("Failed to add the reading timer: {}", strerror(-r)));
    readingTimeout_.reset(wait);
    sd_event_source_set_enabled(wait, SD_EVENT_OFF);
    lastUseUs_ = nowUs();
    update();
    return {};
}

void IdlePolicy::stop() {
    readingWaiters_.clear(); // unanswered: the bus goes with the daemon
    idleTimer_.reset();
    readingTimeout_.reset();
}

uint64_t IdlePolicy::nowUs() const {
    uint64_t now = 0;
    sd_event_now(event_, CLOCK_MONOTONIC, &now);
    return now;
}

void IdlePolicy::update() {
    if (!idleTimer_)
        return; // not started, or stopped
    if (hooks_.inUse()) {
        wasInUse_ = true;
        sd_event_source_set_enabled(idleTimer_.get(), SD_EVENT_OFF);
        if (idle_)
            wake();
        return;
    }
    if (wasInUse_) {
        // The last client or calibration just went: the idle time starts.
        wasInUse_ = false;
        lastUseUs_ = nowUs();
    }
    if (config_.idleTimeoutUs == 0) {
        sd_event_source_set_enabled(idleTimer_.get(), SD_EVENT_OFF);
        if (idle_)
            wake(); // idling was switched off by a reload
        return;
    }
    if (idle_)
        return;
    // Nobody now: idle once nobody came for idle-timeout since the last use.
    sd_event_source_set_time(idleTimer_.get(), lastUseUs_ + config_.idleTimeoutUs);
    sd_event_source_set_enabled(idleTimer_.get(), SD_EVENT_ONESHOT);
}

int IdlePolicy::onIdleTimer(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<IdlePolicy*>(userdata);
    return guardCallback("idle timer", [&] {
        if (self->hooks_.inUse() || self->idle_ || self->config_.idleTimeoutUs == 0)
            return 0;
        if (self->nowUs() < self->lastUseUs_ + self->config_.idleTimeoutUs)
            self->update(); // a GetReading came meanwhile: later
        else
            self->goIdle();
        return 0;
    });
}

void IdlePolicy::goIdle() {
    idle_ = true;
    hooks_.sleep();
}

void IdlePolicy::wake() {
    idle_ = false;
    waking_ = true;
    lastUseUs_ = nowUs();
    // The daemon's state stays "idle" until the source opened (streaming)
    // or failed; either answers the GetReadings waiting.
    hooks_.wake();
}

void IdlePolicy::requestReading(ReadingDone done) {
    lastUseUs_ = nowUs();
    if (std::optional<Reading> reading = hooks_.reading())
        return done(std::move(reading));
    // Idle, or woken and not streaming yet: the first sample answers.
    if (!(idle_ || waking_) || readingWaiters_.size() >= limits_.maxReadingWaiters)
        return done(std::nullopt);
    readingWaiters_.push_back(std::move(done));
    if (readingWaiters_.size() == 1) {
        sd_event_source_set_time(readingTimeout_.get(), nowUs() + limits_.readingTimeoutUs);
        sd_event_source_set_enabled(readingTimeout_.get(), SD_EVENT_ONESHOT);
    }
    if (idle_)
        wake();
    update();
}

void IdlePolicy::answerReadings() {
    waking_ = false;
    if (readingWaiters_.empty())
        return;
    sd_event_source_set_enabled(readingTimeout_.get(), SD_EVENT_OFF);
    const std::optional<Reading> reading = hooks_.reading();
    // Moved out first: an answer may come back here (it cannot today, but
    // a callback must never see the list it is in being changed).
    std::vector<ReadingDone> waiters = std::move(readingWaiters_);
    readingWaiters_.clear();
    for (ReadingDone& done : waiters)
        done(reading);
    // The GetReadings were a use: idle again after idle-timeout.
    update();
}

int IdlePolicy::onReadingTimeout(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<IdlePolicy*>(userdata);
    return guardCallback("reading timeout", [&] {
        self->answerReadings();
        return 0;
    });
}

} // namespace accel
