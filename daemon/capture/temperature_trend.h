// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace accel {

/*
 * How fast the die temperature changes: the least-squares slope of the
 * temperatures seen over the last minute.  A board that is still warming up
 * after power-on (or cooling) moves its offset by up to 0.9 mg per degC
 * (PS-MPU-6000A 6.2) while the poses are captured; calib-wizard run says so
 * while the rate is above kWarmingCPerMinute.
 *
 * The slope needs kMinSpanNs of history: over a shorter one, one 0.1 degC
 * step of a quantized source (Sensor.Temperature) would look like a trend.
 * Fixed memory: one point per kPointIntervalNs, a minute's worth.
 */
class TemperatureTrend {
public:
    static constexpr double kWarmingCPerMinute = 0.5;
    static constexpr int64_t kWindowNs = 60'000'000'000;
    static constexpr int64_t kMinSpanNs = 30'000'000'000;
    static constexpr int64_t kPointIntervalNs = 500'000'000;

    // A temperature at `timeNs` (any monotonic clock).  NaN is ignored; a
    // clock that goes backwards starts the history again.
    void add(int64_t timeNs, double celsius);
    void reset() { size_ = 0; }

    std::optional<double> latest() const;
    // degC per minute; nullopt before kMinSpanNs of history.
    std::optional<double> ratePerMinute() const;
    // |rate| above kWarmingCPerMinute.
    bool changing() const;

private:
    struct Point {
        int64_t timeNs = 0;
        double celsius = 0;
    };
    static constexpr size_t kCapacity = size_t(kWindowNs / kPointIntervalNs) + 2;

    const Point& at(size_t i) const { return points_[(head_ + i) % kCapacity]; }
    void dropOlderThan(int64_t timeNs);

    std::array<Point, kCapacity> points_{};
    size_t head_ = 0; // oldest point
    size_t size_ = 0;
};

} // namespace accel
