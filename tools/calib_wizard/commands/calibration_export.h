// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fit/thermal.h"
#include "views/calibration_view.h"

/*
 * show --format: the calibration in use as the parameters of the tools people
 * use next (docs/exports.md).  accelcal's model is A = S (V - O) with S
 * symmetric (six scale and cross-axis terms) and O in m/s^2, V = counts x
 * scale; where a tool's model is smaller, what is lost is said.
 *
 *  - ardupilot: INS_ACCOFFS_{X,Y,Z} = O (m/s^2, subtracted as accelcal does),
 *    INS_ACCSCAL_{X,Y,Z} = diag(S): ArduPilot corrects
 *    a = INS_ACCSCAL * (v - INS_ACCOFFS) per axis, so the cross-axis terms
 *    are dropped;
 *  - px4: CAL_ACC0_{X,Y,Z}OFF = O, CAL_ACC0_{X,Y,Z}SCALE = diag(S), in
 *    QGroundControl's parameter file layout: PX4 corrects
 *    a = R diag(scale) (v - offset), the same per-axis model;
 *  - imu_tk: CalibratedTriad's text file: the misalignment T, the scale K and
 *    the bias B, with T K = S exactly (K = diag(S), T = S K^-1, unit
 *    diagonal) and B = O; imu_tk corrects a = T K (v - B);
 *  - json: show --json.
 */
namespace accel::cli {

enum class ExportFormat { Json, ArduPilot, Px4, ImuTk };

// "json", "ardupilot", "px4", "imu_tk".
std::optional<ExportFormat> parseExportFormat(std::string_view name);

struct ExportedCalibration {
    std::string text;                 // for stdout: the tool's own file
    std::vector<std::string> caveats; // what the tool's model cannot hold (also in `text`
                                      // as comments where the format has them)
    bool caveatsInText = false;       // false: the caller says them on stderr
};

// InvalidArgs-like failures are the caller's: `calibration` must hold a model.
ExportedCalibration exportCalibration(ExportFormat format, const CalibrationSummary& calibration);

/*
 * The thermal model O(T) as PX4's accelerometer temperature compensation
 * (docs/exports.md): PX4 subtracts offset = X0 + X1 dT + X2 dT^2 + X3 dT^3,
 * dT = clamp(T, TMIN, TMAX) - TREF, per axis (TC_A0_Xk_i, i = 0, 1, 2 for
 * x, y, z), as accelcal subtracts d(T) held outside [minC, maxC]:
 * TC_A0_X1_i = c1, TC_A0_X2_i = c2, X0 = X3 = 0, TC_A0_TREF = T0, TMIN and
 * TMAX the range, TC_A0_SCL_i = 1 (sensitivity is not modelled), in
 * QGroundControl's parameter file layout.
 */
ExportedCalibration exportPx4Thermal(const ThermalDrift& drift);

// The same parameters by name, for --json: {"TC_A_ENABLE": 1, "TC_A0_TREF": .., ...}.
nlohmann::json px4ThermalParameters(const ThermalDrift& drift);

} // namespace accel::cli
