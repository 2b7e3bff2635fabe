// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

namespace accel {

/*
 * One accelerometer reading exactly as the driver delivered it: raw counts
 * per axis (the chip's signed 16-bit registers) and the driver's timestamp.
 * Conversion to m/s^2 (counts x in_accel_scale) and the calibration are
 * applied downstream, so that captures keep the raw data.  The die
 * temperature comes from the same scan (or read) as the counts; it is
 * already in degrees C because only the source knows in_temp_offset/scale.
 * The gyro's counts come from the same record too (x in_anglvel_scale,
 * SourceInfo::gyroScale, is rad/s), where the device has a gyro and it is
 * not turned off (accelcald.conf `gyroscope = false`).
 */
struct Sample {
    std::array<int16_t, 3> counts{}; // x, y, z in the sensor's own frame
    int64_t timestampNs = 0;         // driver timestamp (CLOCK_REALTIME/BOOTTIME per driver)
    // Die temperature, degrees C; NaN when the device has no temperature channel.
    double temperatureC = std::numeric_limits<double>::quiet_NaN();
    // anglvel x, y, z counts; nullopt without a gyro (or with it turned off).
    std::optional<std::array<int16_t, 3>> gyroCounts;
};

} // namespace accel
