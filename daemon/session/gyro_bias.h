// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>

#include <nlohmann/json.hpp>

#include "fit/model.h"
#include "session/start_request.h"
#include "store/gyro_calibration.h"
#include "wizard/calibration_wizard.h"

namespace accel {

/*
 * The gyro's bias from the still poses of a calibration run (issue 24), as
 * ArduPilot and PX4 take it at boot, but from every pose: each pose's mean
 * (counts, wizard/gyro_pose.h) times in_anglvel_scale is one measurement of
 * it; the bias is their mean, its uncertainty their standard error
 * (sample standard deviation / sqrt(n)), which also carries any drift
 * between the poses.  Nullopt with fewer than kMinGyroPoses poses or no
 * gyro scale.
 */
std::optional<GyroCalibration> estimateGyroBias(std::span<const Vec3> poseMeansCounts,
                                                double gyroScale);

// The bias of the poses `wizard` captured, on `device`'s gyro (none without).
std::optional<GyroCalibration> gyroBiasOf(const CalibrationWizard& wizard,
                                          const std::optional<SessionDevice>& device);

// {"bias": [x, y, z], "bias_stderr": [...], "poses": n, "units": "rad/s"}:
// the fit report's "gyro" (docs/json.md).
nlohmann::json gyroBiasToJson(const GyroCalibration& gyro);

} // namespace accel
