// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>

#include "base/result.h"
#include "fit/gyro_fit.h"
#include "fit/model.h"

/*
 * The gyroscope's part of a calibration (issue 24): its zero-rate bias, as
 * the still poses of the calibration measured it, which accelcald subtracts
 * from every gyro reading it serves, and, when the moves between the poses
 * determined them and they held out (fit/gyro_fit.h), its scale factors K
 * and misalignment T: W = T K (v - b).  In the store, a section after
 * [calibration], in files of format accelcal-calibration/2, /3 when it
 * holds T and K:
 *
 *   [gyro]
 *   bias = 0.0261 -0.0402 0.0139      rad/s, the mean over the still poses
 *   bias_stderr = 4e-05 3e-05 5e-05   rad/s, its standard error
 *   poses = 9                          the still poses it was measured over
 *   scale = 1.021 0.976 1.009          K's diagonal (format /3)
 *   misalignment.row0 = 1 0.011 -0.017 T, ones on its diagonal (format /3)
 *   misalignment.row1 = -0.009 1 0.014
 *   misalignment.row2 = 0.019 -0.010 1
 *
 * Files without it (every file written before, format /1) read as before.
 */
namespace accel {

// T and K of W = T K (v - b): imu_tk's convention, T with a unit diagonal.
struct GyroAxes {
    Vec3 scale = Vec3::Ones();            // K's diagonal
    Mat3 misalignment = Mat3::Identity(); // T
    bool operator==(const GyroAxes&) const = default;

    Mat3 matrix() const { return misalignment * scale.asDiagonal(); } // T K
};

struct GyroCalibration {
    Vec3 bias = Vec3::Zero();       // rad/s
    Vec3 biasStderr = Vec3::Zero(); // rad/s
    unsigned poses = 0;
    std::optional<GyroAxes> axes; // format /3; none: the sensor's own axes
    bool operator==(const GyroCalibration&) const = default;
};

inline constexpr const char* kGyroSection = "gyro";
// Twice the datasheet's worst zero-rate output (+-20 deg/s initial, +-20
// more over temperature): more is a broken measurement, not a gyro.
inline constexpr double kMaxGyroBias = 1.4; // rad/s, 80 deg/s
// A mean and its spread need two poses; more than a design has is garbage.
inline constexpr unsigned kMinGyroPoses = 2;
inline constexpr unsigned kMaxGyroPoses = 1000;

/*
 * The bounds on a stored T and K are the fit's (fit/gyro_fit.h: 1 +- 10 %
 * and 0.1, three times the datasheet's +-3 % sensitivity and +-2 %
 * cross-axis): beyond them a file is broken or hand-edited, not a chip.
 */
using fit::kMaxGyroMisalignment;
using fit::kMaxGyroScaleError;

// Finite, within the limits above, stderr >= 0, and any axes within theirs.
Result<void> validateGyroCalibration(const GyroCalibration& gyro);
// K within 1 +- kMaxGyroScaleError, T's diagonal 1 and the rest within
// +-kMaxGyroMisalignment, all finite.
Result<void> validateGyroAxes(const GyroAxes& axes);

} // namespace accel
