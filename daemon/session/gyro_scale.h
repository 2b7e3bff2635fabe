// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/calibrate.h"
#include "fit/gyro_fit.h"
#include "store/gyro_calibration.h"
#include "wizard/calibration_wizard.h"

namespace accel {

/*
 * The gyro's scale and misalignment from the live nine-pose run (issue 24,
 * item 4): the moves the wizard kept between consecutive poses
 * (wizard/gyro_moves.h), integrated by fit/gyro_fit.h with the bias held
 * at the poses' (session/gyro_bias.h), and gravity at each pose the
 * calibrated accelerometer's reading of its mean, so after the
 * accelerometer's fit.  With nine poses there are eight moves: too few to
 * halve (each half must hold GyroFitOptions::minMoves), so every move is
 * measured by a fit of the others (leave-one-move-out).  Applied only as
 * the offline fit decides (fit::judgeGyroFit()), and only within the
 * store's bounds (store/gyro_calibration.h).
 */
struct GyroScaleOutcome {
    std::optional<fit::GyroFit> fit; // none: too few moves, or none usable
    std::optional<fit::GyroHeldOut> heldOut;
    fit::GyroVerdict verdict;
    size_t moves = 0;                  // used
    size_t dropped = 0;                // kept out of the fit (a hole, saturation, too long)
    std::vector<std::string> warnings; // why each dropped move was

    // T and K to store and apply, when the verdict says they apply.
    std::optional<GyroAxes> axes() const;
};

// `report` is the accelerometer's fit of the same run; `gyroScale` the
// device's in_anglvel_scale (rad/s per count), `bias` in rad/s.
GyroScaleOutcome fitGyroScaleOfRun(const CalibrationWizard& wizard, const CalibrationReport& report,
                                   double gyroScale, const Vec3& bias,
                                   const fit::GyroFitOptions& options = {});

/*
 * The fit report's "gyro" (docs/json.md): gyroBiasToJson()'s bias, and the
 * names `calib-wizard fit --gyro --json` prints for the rest (rests, moves,
 * rotation_deg, scale, misalignment, their stderrs, held_out, scale_applies,
 * verdict, warnings, ...), plus moves_dropped.
 */
nlohmann::json gyroRunToJson(const GyroCalibration& gyro, const GyroScaleOutcome& scale);

} // namespace accel
