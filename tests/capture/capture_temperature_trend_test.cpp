// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>

#include <gtest/gtest.h>

#include "capture/temperature_trend.h"

using accel::TemperatureTrend;

namespace {

constexpr int64_t kSecond = 1'000'000'000;

// A source quantized as Sensor.Temperature is: announced in 0.1 degC steps.
double quantized(double celsius) {
    return std::round(celsius * 10) / 10;
}

} // namespace

TEST(TemperatureTrend, NoRateBeforeThirtySecondsOfHistory) {
    TemperatureTrend trend;
    for (int s = 0; s < 30; ++s)
        trend.add(s * kSecond, 25 + 0.1 * s);
    EXPECT_FALSE(trend.ratePerMinute());
    EXPECT_FALSE(trend.changing());
    EXPECT_DOUBLE_EQ(*trend.latest(), 25 + 0.1 * 29);
    trend.add(30 * kSecond, 28);
    ASSERT_TRUE(trend.ratePerMinute());
    EXPECT_NEAR(*trend.ratePerMinute(), 6.0, 1e-9);
    EXPECT_TRUE(trend.changing());
}

TEST(TemperatureTrend, AWarmUpIsSeenAndASettledDieIsNot) {
    // 15 degC with tau 120 s, polled at 4 Hz through a 0.1 degC quantizer.
    TemperatureTrend trend;
    bool warned = false, settledQuiet = true;
    for (int64_t t = 0; t < 3600 * 4; ++t) {
        const double seconds = double(t) / 4;
        trend.add(t * kSecond / 4, quantized(40 + 15 * (1 - std::exp(-seconds / 120))));
        if (seconds > 40 && seconds < 300)
            warned = warned || trend.changing();
        // An hour on the die is steady within the quantizer: no warning.
        if (seconds > 1500)
            settledQuiet = settledQuiet && !trend.changing();
    }
    EXPECT_TRUE(warned);
    EXPECT_TRUE(settledQuiet);
}

TEST(TemperatureTrend, OneQuantizerStepIsNoTrend) {
    TemperatureTrend trend;
    for (int s = 0; s <= 60; ++s)
        trend.add(s * kSecond, s < 30 ? 30.0 : 30.1);
    ASSERT_TRUE(trend.ratePerMinute());
    EXPECT_LT(std::fabs(*trend.ratePerMinute()), TemperatureTrend::kWarmingCPerMinute);
}

TEST(TemperatureTrend, CoolingCountsAndNanAndABackwardClockAreHandled) {
    TemperatureTrend trend;
    for (int s = 0; s <= 40; ++s) {
        trend.add(s * kSecond, 50 - 0.05 * s);
        trend.add(s * kSecond + 1, std::nan(""));
    }
    EXPECT_NEAR(*trend.ratePerMinute(), -3.0, 1e-9);
    EXPECT_TRUE(trend.changing());
    trend.add(5 * kSecond, 20);
    EXPECT_FALSE(trend.ratePerMinute());
    EXPECT_DOUBLE_EQ(*trend.latest(), 20);
}

TEST(TemperatureTrend, MemoryIsAMinuteWhateverTheInputRate) {
    TemperatureTrend trend;
    // 1 kHz for ten minutes at a steady 1 degC/min: the window follows.
    for (int64_t ms = 0; ms <= 600'000; ++ms)
        trend.add(ms * 1'000'000, 30 + double(ms) / 60'000);
    EXPECT_NEAR(*trend.ratePerMinute(), 1.0, 1e-3);
}
