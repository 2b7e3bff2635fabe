// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "sensor/timestamp_tracker.h"

namespace accel {
namespace {

constexpr int64_t kPeriod = 20'000'000; // 50 Hz

TEST(TimestampTracker, RegularStreamHasNoGaps) {
    TimestampTracker t(kPeriod);
    for (int64_t i = 0; i < 100; ++i)
        t.observe(1'000'000'000 + i * kPeriod + (i % 3) * 1'000'000); // jitter < 0.5 period
    EXPECT_EQ(t.gaps(), 0u);
    EXPECT_EQ(t.lostSamples(), 0u);
    EXPECT_EQ(t.backwardSteps(), 0u);
}

TEST(TimestampTracker, CountsGapsAndLostSamples) {
    TimestampTracker t(kPeriod);
    t.observe(0);
    t.observe(kPeriod);
    t.observe(4 * kPeriod); // 2 samples missing
    t.observe(5 * kPeriod);
    t.observe(5 * kPeriod + 2 * kPeriod - 1); // ~1 missing
    EXPECT_EQ(t.gaps(), 2u);
    EXPECT_EQ(t.lostSamples(), 3u);
}

TEST(TimestampTracker, OnePointFivePeriodsIsTheThreshold) {
    TimestampTracker t(kPeriod);
    t.observe(0);
    t.observe(kPeriod * 3 / 2); // exactly 1.5: not a gap
    EXPECT_EQ(t.gaps(), 0u);
    t.observe(kPeriod * 3 / 2 + kPeriod * 3 / 2 + 1);
    EXPECT_EQ(t.gaps(), 1u);
}

TEST(TimestampTracker, RepeatsAndReordersAreBackwardSteps) {
    TimestampTracker t(kPeriod);
    t.observe(100);
    t.observe(100);
    t.observe(50);
    EXPECT_EQ(t.backwardSteps(), 2u);
    EXPECT_EQ(t.gaps(), 0u);
}

TEST(TimestampTracker, RestartForgetsThePreviousSession) {
    TimestampTracker t(kPeriod);
    t.observe(0);
    t.restart();
    t.observe(100 * kPeriod);
    EXPECT_EQ(t.gaps(), 0u);
}

TEST(TimestampTracker, WithoutAPeriodNothingIsJudged) {
    TimestampTracker t;
    t.observe(0);
    t.observe(1'000'000'000);
    EXPECT_EQ(t.gaps(), 0u);
}

} // namespace
} // namespace accel
