// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include "base/result.h"
#include "fit/model.h"

/*
 * The gyroscope's part of a calibration (issue 24): its zero-rate bias, as
 * the still poses of the calibration measured it, which accelcald subtracts
 * from every gyro reading it serves.  In the store, a section after
 * [calibration], in files of format accelcal-calibration/2:
 *
 *   [gyro]
 *   bias = 0.0261 -0.0402 0.0139      rad/s, the mean over the still poses
 *   bias_stderr = 4e-05 3e-05 5e-05   rad/s, its standard error
 *   poses = 9                          the still poses it was measured over
 *
 * Files without it (every file written before, format /1) read as before.
 */
namespace accel {

struct GyroCalibration {
    Vec3 bias = Vec3::Zero();       // rad/s
    Vec3 biasStderr = Vec3::Zero(); // rad/s
    unsigned poses = 0;
    bool operator==(const GyroCalibration&) const = default;
};

inline constexpr const char* kGyroSection = "gyro";
// Twice the datasheet's worst zero-rate output (+-20 deg/s initial, +-20
// more over temperature): more is a broken measurement, not a gyro.
inline constexpr double kMaxGyroBias = 1.4; // rad/s, 80 deg/s
// A mean and its spread need two poses; more than a design has is garbage.
inline constexpr unsigned kMinGyroPoses = 2;
inline constexpr unsigned kMaxGyroPoses = 1000;

// Finite, within the limits above, stderr >= 0.
Result<void> validateGyroCalibration(const GyroCalibration& gyro);

} // namespace accel
