// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>

namespace accel {

/*
 * One accelerometer reading exactly as the driver delivered it: raw counts
 * per axis (the chip's signed 16-bit registers) and the driver's timestamp.
 * Conversion to m/s^2 (counts x in_accel_scale) and the calibration are
 * applied downstream, so that captures keep the raw data.
 */
struct Sample {
    std::array<int16_t, 3> counts{}; // x, y, z in the sensor's own frame
    int64_t timestampNs = 0;         // driver timestamp (CLOCK_REALTIME/BOOTTIME per driver)
};

} // namespace accel
