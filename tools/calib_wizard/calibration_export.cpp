// SPDX-License-Identifier: LGPL-2.1-or-later
#include "calibration_export.h"

#include <fmt/format.h>

#include "base/text_escape.h"
#include "output.h"

namespace accel::cli {

namespace {

constexpr const char* kAxes[] = {"X", "Y", "Z"};

// Enough digits that the tool's float reads back what the fit said.
std::string parameterValue(double value) {
    return fmt::format("{:.9g}", value);
}

std::string origin(const CalibrationSummary& c) {
    // The id and the device come from the daemon: escaped, so that they
    // can neither end the comment line nor drive a terminal.
    return fmt::format("accelcal calibration {} of {}, made {}",
                       c.id.empty() ? "(no id)" : escapeControl(c.id),
                       c.device.empty() ? "the sensor" : escapeControl(c.device),
                       formatTimestampUs(c.createdAtUs));
}

// What keeping only S's diagonal does to readings: the tools below apply a
// per-axis scale, so the cross-axis terms are lost.
std::string diagonalCaveat(const CalibrationSummary& c, const char* tool) {
    CalibrationModel diagonal = *c.model;
    diagonal.S = Mat3(c.model->S.diagonal().asDiagonal());
    const CalibrationChange change = compareModels(diagonal, *c.model, c.gravity);
    return fmt::format("{} scales each axis on its own (diagonal scale only): S's cross-axis "
                       "terms are dropped, which moves readings by up to {:.2f} mg (rms {:.2f} "
                       "mg) at |a| = g",
                       tool, change.max / kMilliG, change.rms / kMilliG);
}

std::string axesCaveat(const char* tool) {
    return fmt::format("the axes are the sensor's own (IIO x, y, z) and the offsets are in m/s^2 "
                       "of V = counts x scale; {} applies these in the frame its driver reports, "
                       "before the board rotation: map the axes if that frame is not the "
                       "sensor's",
                       tool);
}

void appendComments(std::string& out, const std::vector<std::string>& caveats) {
    for (const std::string& caveat : caveats)
        out += "# Caveat: " + caveat + ".\n";
}

// ArduPilot's and PX4's parameter files: `header`, the caveats as comments,
// `heading`, then a line a parameter, `line(offset, axis, value)`: the
// offsets, then S's diagonal, x, y, z.  Both tools correct per axis, and so
// drop S's cross-axis terms.
template <typename Line>
ExportedCalibration perAxisParameters(const CalibrationSummary& c, const char* tool,
                                      std::string otherSensors, std::string header,
                                      std::string_view heading, Line line) {
    ExportedCalibration out;
    out.caveatsInText = true;
    out.caveats = {diagonalCaveat(c, tool), axesCaveat(tool), std::move(otherSensors)};
    out.text = std::move(header);
    appendComments(out.text, out.caveats);
    out.text += heading;
    for (int i = 0; i < 3; ++i)
        out.text += line(true, kAxes[i], parameterValue(c.model->O[i]));
    for (int i = 0; i < 3; ++i)
        out.text += line(false, kAxes[i], parameterValue(c.model->S(i, i)));
    return out;
}

ExportedCalibration ardupilot(const CalibrationSummary& c) {
    return perAxisParameters(
        c, "ArduPilot",
        "for the second or third IMU the names are INS_ACC2OFFS_* / INS_ACC2SCAL_* "
        "and INS_ACC3OFFS_* / INS_ACC3SCAL_*",
        fmt::format("# {}, for ArduPilot (load with MAVProxy 'param load' or Mission "
                    "Planner).\n"
                    "# ArduPilot corrects a = INS_ACCSCAL * (v - INS_ACCOFFS) per axis: "
                    "INS_ACCOFFS is accelcal's O\n"
                    "# (m/s^2, subtracted: the same sign), INS_ACCSCAL is S's diagonal.\n",
                    origin(c)),
        "", [](bool offset, const char* axis, const std::string& value) {
            return fmt::format("INS_ACC{}_{} {}\n", offset ? "OFFS" : "SCAL", axis, value);
        });
}

ExportedCalibration px4(const CalibrationSummary& c) {
    return perAxisParameters(
        c, "PX4",
        "PX4 applies CAL_ACC0_* only to the sensor whose device id is CAL_ACC0_ID: set "
        "that on the vehicle (it is not known here); CAL_ACC1_* for a second one",
        fmt::format("# {}, for PX4 (QGroundControl: Parameters > Tools > Load from "
                    "file).\n"
                    "# PX4 corrects a = R diag(CAL_ACC0_xSCALE) (v - CAL_ACC0_xOFF): "
                    "xOFF is accelcal's O (m/s^2,\n"
                    "# subtracted: the same sign), xSCALE is S's diagonal.\n",
                    origin(c)),
        "#\n# Vehicle-Id Component-Id Name Value Type\n",
        // Type 9: MAV_PARAM_TYPE_REAL32.
        [](bool offset, const char* axis, const std::string& value) {
            return fmt::format("1\t1\tCAL_ACC0_{}{}\t{}\t9\n", axis, offset ? "OFF" : "SCALE",
                               value);
        });
}

ExportedCalibration imuTk(const CalibrationSummary& c) {
    // imu_tk's load() reads 21 numbers with operator>>: no room for a
    // comment, so the caveats go to stderr.
    ExportedCalibration out;
    out.caveats = {
        "imu_tk: the misalignment is imu_tk's general form (six terms, unit diagonal), T = S "
        "K^-1 with K = diag(S), so that T K = S exactly; imu_tk's own accelerometer fit "
        "estimates three of them",
        "imu_tk: the bias is accelcal's O in m/s^2 of V = counts x scale (" +
            parameterValue(c.scale) +
            " m/s^2 per count): feed imu_tk readings in m/s^2, not raw counts"};
    const Mat3& S = c.model->S;
    auto row = [](double a, double b, double d) {
        return fmt::format("{} {} {}\n", parameterValue(a), parameterValue(b), parameterValue(d));
    };
    for (int i = 0; i < 3; ++i)
        out.text += row(i == 0 ? 1.0 : S(i, 0) / S(0, 0), i == 1 ? 1.0 : S(i, 1) / S(1, 1),
                        i == 2 ? 1.0 : S(i, 2) / S(2, 2));
    out.text += '\n';
    for (int i = 0; i < 3; ++i)
        out.text += row(i == 0 ? S(0, 0) : 0.0, i == 1 ? S(1, 1) : 0.0, i == 2 ? S(2, 2) : 0.0);
    out.text += '\n';
    for (int i = 0; i < 3; ++i)
        out.text += parameterValue(c.model->O[i]) + "\n";
    out.text += '\n';
    return out;
}

} // namespace

std::optional<ExportFormat> parseExportFormat(std::string_view name) {
    if (name == "json")
        return ExportFormat::Json;
    if (name == "ardupilot")
        return ExportFormat::ArduPilot;
    if (name == "px4")
        return ExportFormat::Px4;
    if (name == "imu_tk")
        return ExportFormat::ImuTk;
    return std::nullopt;
}

ExportedCalibration exportCalibration(ExportFormat format, const CalibrationSummary& c) {
    switch (format) {
    case ExportFormat::ArduPilot:
        return ardupilot(c);
    case ExportFormat::Px4:
        return px4(c);
    case ExportFormat::ImuTk:
        return imuTk(c);
    case ExportFormat::Json:
        break;
    }
    return {calibrationToJson(c).dump(2) + "\n", {}, true};
}

} // namespace accel::cli
