// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

namespace accel {

/*
 * One sample after the correction (sensor/correction.h): what the readings
 * socket, GetReading() and the encoded batches carry.  Plain data, so that
 * the stream and bus layers need neither Eigen nor the sensor's code.
 */
struct Reading {
    uint64_t seq = 0;                  // monotonically increasing, gaps mean lost samples
    int64_t timestampNs = 0;           // the driver's timestamp
    std::array<double, 3> corrected{}; // A = S (V - O), m/s^2
    std::array<double, 3> raw{};       // V = counts x scale, m/s^2, uncalibrated
    std::array<int16_t, 3> counts{};
    // The sample's die temperature, degrees C; NaN when the device gives none.
    double temperatureC = std::numeric_limits<double>::quiet_NaN();
    // The gyro, rad/s, its bias removed (the calibration's or the natural
    // rests' estimate: service/gyro_bias_watch.h); nullopt without a gyro.
    std::optional<std::array<double, 3>> gyro;
    // The same gyro sample uncorrected, set with `gyro`: counts x
    // in_anglvel_scale, rad/s, nothing subtracted, and the chip's counts
    // (the socket's gyro_raw: a bias fit needs what no bias was taken from).
    std::array<double, 3> gyroRaw{};
    std::array<int16_t, 3> gyroCounts{};
};

} // namespace accel
