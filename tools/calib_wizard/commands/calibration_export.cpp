// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/calibration_export.h"

#include <fmt/format.h>

#include "base/text_escape.h"
#include "views/output.h"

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

/*
 * The tools that correct per axis, and so drop S's cross-axis terms: their
 * parameter files differ only in their text.  A file is a comment line that
 * says where it comes from and how to load it, `model`, the caveats as
 * comments, `heading`, then one `line` a parameter: the offsets, then S's
 * diagonal, x, y, z.
 */
struct PerAxisTool {
    const char* name;         // as the comments and caveats call it
    const char* loadWith;     // how the file is loaded
    const char* model;        // comment lines: how the tool corrects, in its names
    const char* otherSensors; // a caveat: the names for another IMU
    const char* heading;      // between the comments and the parameters
    const char* offsetKind;   // {kind} of an offset's line
    const char* scaleKind;    // {kind} of a scale's line
    const char* line;         // a parameter: {axis} X, Y or Z, {kind}, {value}
};

constexpr PerAxisTool kArduPilot{
    "ArduPilot",
    "load with MAVProxy 'param load' or Mission Planner",
    "# ArduPilot corrects a = INS_ACCSCAL * (v - INS_ACCOFFS) per axis: INS_ACCOFFS is "
    "accelcal's O\n"
    "# (m/s^2, subtracted: the same sign), INS_ACCSCAL is S's diagonal.\n",
    "for the second or third IMU the names are INS_ACC2OFFS_* / INS_ACC2SCAL_* and "
    "INS_ACC3OFFS_* / INS_ACC3SCAL_*",
    "",
    "OFFS",
    "SCAL",
    "INS_ACC{kind}_{axis} {value}\n",
};

constexpr PerAxisTool kPx4{
    "PX4",
    "QGroundControl: Parameters > Tools > Load from file",
    "# PX4 corrects a = R diag(CAL_ACC0_xSCALE) (v - CAL_ACC0_xOFF): xOFF is accelcal's O "
    "(m/s^2,\n"
    "# subtracted: the same sign), xSCALE is S's diagonal.\n",
    "PX4 applies CAL_ACC0_* only to the sensor whose device id is CAL_ACC0_ID: set that on the "
    "vehicle (it is not known here); CAL_ACC1_* for a second one",
    "#\n# Vehicle-Id Component-Id Name Value Type\n",
    "OFF",
    "SCALE",
    // QGroundControl's layout; type 9 is MAV_PARAM_TYPE_REAL32.
    "1\t1\tCAL_ACC0_{axis}{kind}\t{value}\t9\n",
};

ExportedCalibration perAxisParameters(const CalibrationSummary& c, const PerAxisTool& tool) {
    ExportedCalibration out;
    out.caveatsInText = true;
    out.caveats = {diagonalCaveat(c, tool.name), axesCaveat(tool.name), tool.otherSensors};
    out.text =
        fmt::format("# {}, for {} ({}).\n{}", origin(c), tool.name, tool.loadWith, tool.model);
    appendComments(out.text, out.caveats);
    out.text += tool.heading;
    auto line = [&](const char* kind, int axis, double value) {
        // The format is the table's; what goes into it is only arguments.
        return fmt::format(fmt::runtime(tool.line), fmt::arg("kind", kind),
                           fmt::arg("axis", kAxes[axis]), fmt::arg("value", parameterValue(value)));
    };
    for (int i = 0; i < 3; ++i)
        out.text += line(tool.offsetKind, i, c.model->O[i]);
    for (int i = 0; i < 3; ++i)
        out.text += line(tool.scaleKind, i, c.model->S(i, i));
    return out;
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

nlohmann::json px4ThermalParameters(const ThermalDrift& d) {
    nlohmann::json out = nlohmann::json::object();
    out["TC_A_ENABLE"] = 1;
    for (int power = 0; power < 4; ++power)
        for (int axis = 0; axis < 3; ++axis)
            out[fmt::format("TC_A0_X{}_{}", power, axis)] =
                power == 1 || power == 2 ? d.coefficients[size_t(axis)][size_t(power - 1)] : 0.0;
    for (int axis = 0; axis < 3; ++axis)
        out[fmt::format("TC_A0_SCL_{}", axis)] = 1.0;
    out["TC_A0_TREF"] = d.referenceC;
    out["TC_A0_TMIN"] = d.minC;
    out["TC_A0_TMAX"] = d.maxC;
    return out;
}

ExportedCalibration exportPx4Thermal(const ThermalDrift& d) {
    ExportedCalibration out;
    out.caveatsInText = true;
    out.caveats = {
        "PX4 applies TC_A0_* only to the accelerometer whose device id is TC_A0_ID: set that on "
        "the vehicle (it is not known here)",
        "the offsets are m/s^2 of the sensor's own axes (IIO x, y, z), as accelcal's O: map the "
        "axes first where PX4 uses another frame",
        "PX4 subtracts the offset before CAL_ACC0_*: its calibration must have been made at "
        "TC_A0_TREF, the temperature of accelcal's"};
    out.text = "# accelcal thermal drift O(T), for PX4's temperature compensation "
               "(QGroundControl: Parameters > Tools > Load from file).\n"
               "# PX4 subtracts X0 + X1 dT + X2 dT^2 + X3 dT^3, dT = clamp(T, TMIN, TMAX) - "
               "TREF, per axis (_0 x, _1 y, _2 z).\n";
    appendComments(out.text, out.caveats);
    out.text += "#\n# Vehicle-Id Component-Id Name Value Type\n";
    const nlohmann::json parameters = px4ThermalParameters(d);
    for (const auto& [name, value] : parameters.items())
        // Type 6 is MAV_PARAM_TYPE_INT32, 9 MAV_PARAM_TYPE_REAL32.
        out.text +=
            value.is_number_integer()
                ? fmt::format("1\t1\t{}\t{}\t6\n", name, value.get<int>())
                : fmt::format("1\t1\t{}\t{}\t9\n", name, parameterValue(value.get<double>()));
    return out;
}

ExportedCalibration exportCalibration(ExportFormat format, const CalibrationSummary& c) {
    switch (format) {
    case ExportFormat::ArduPilot:
        return perAxisParameters(c, kArduPilot);
    case ExportFormat::Px4:
        return perAxisParameters(c, kPx4);
    case ExportFormat::ImuTk:
        return imuTk(c);
    case ExportFormat::Json:
        break;
    }
    return {calibrationToJson(c).dump(2) + "\n", {}, true};
}

} // namespace accel::cli
