// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <array>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "base/units.h"
#include "commands/calibration_export.h"

namespace accel::cli {
namespace {

// A known calibration with cross-axis terms, so that what a per-axis tool
// loses is not nothing.
CalibrationSummary known() {
    CalibrationSummary c;
    c.calibrated = true;
    c.id = "0123456789abcdef0123456789abcdef";
    c.device = "mpu6050";
    c.method = "gauss-newton/9";
    c.createdAtUs = 1797071821123456;
    c.scale = 0.000598;
    c.gravity = kStandardGravity;
    CalibrationModel m;
    m.S << 1.01, 0.002, -0.001, 0.002, 0.99, 0.003, -0.001, 0.003, 1.005;
    m.O << 0.05, -0.12, 0.31;
    c.model = m;
    return c;
}

std::map<std::string, double> parameters(const std::string& text, bool px4) {
    std::map<std::string, double> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream words(line);
        std::string name;
        double value = 0;
        if (px4) {
            int vehicle = 0, component = 0, type = 0;
            words >> vehicle >> component >> name >> value >> type;
            EXPECT_EQ(vehicle, 1);
            EXPECT_EQ(component, 1);
            EXPECT_EQ(type, 9) << line;
        } else {
            words >> name >> value;
        }
        EXPECT_TRUE(words) << line;
        out[name] = value;
    }
    return out;
}

// The six parameters of a per-axis tool are exactly known()'s offset and
// the diagonal of its S: `names` are the x, y, z offsets', then the scales'.
void expectOffsetAndDiagonal(const ExportedCalibration& out, ExportFormat format,
                             const std::array<const char*, 6>& names) {
    constexpr double kExpected[] = {0.05, -0.12, 0.31, 1.01, 0.99, 1.005};
    const auto p = parameters(out.text, format == ExportFormat::Px4);
    ASSERT_EQ(p.size(), 6u) << out.text;
    for (size_t i = 0; i < names.size(); ++i)
        EXPECT_DOUBLE_EQ(p.at(names[i]), kExpected[i]) << names[i];
}

// known() exported for a per-axis tool, its parameters checked as above.
ExportedCalibration perAxisExport(ExportFormat format, const std::array<const char*, 6>& names) {
    ExportedCalibration out = exportCalibration(format, known());
    expectOffsetAndDiagonal(out, format, names);
    return out;
}

TEST(CalibrationExport, TextFromTheDaemonCannotBreakACommentLine) {
    CalibrationSummary c = known();
    c.device = "mpu6050\nINS_ACCOFFS_X 99";
    const ExportedCalibration out = exportCalibration(ExportFormat::ArduPilot, c);
    EXPECT_EQ(out.text.find("\nINS_ACCOFFS_X 99"), std::string::npos) << out.text;
    EXPECT_EQ(parameters(out.text, false).at("INS_ACCOFFS_X"), 0.05);
}

TEST(CalibrationExport, FormatsByName) {
    EXPECT_EQ(parseExportFormat("ardupilot"), ExportFormat::ArduPilot);
    EXPECT_EQ(parseExportFormat("px4"), ExportFormat::Px4);
    EXPECT_EQ(parseExportFormat("imu_tk"), ExportFormat::ImuTk);
    EXPECT_EQ(parseExportFormat("json"), ExportFormat::Json);
    EXPECT_FALSE(parseExportFormat("mavlink"));
}

TEST(CalibrationExport, ArduPilotIsTheOffsetAndTheDiagonalWithItsCaveat) {
    const ExportedCalibration out =
        perAxisExport(ExportFormat::ArduPilot, {"INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z",
                                                "INS_ACCSCAL_X", "INS_ACCSCAL_Y", "INS_ACCSCAL_Z"});
    EXPECT_TRUE(out.caveatsInText);
    EXPECT_NE(out.text.find("# accelcal calibration 0123456789abcdef0123456789abcdef of mpu6050"),
              std::string::npos);
    EXPECT_NE(out.text.find("ArduPilot corrects a = INS_ACCSCAL * (v - INS_ACCOFFS) per axis"),
              std::string::npos);
    EXPECT_NE(out.text.find("# Caveat: ArduPilot scales each axis on its own (diagonal scale "
                            "only): S's cross-axis terms are dropped, which moves readings by up "
                            "to "),
              std::string::npos)
        << out.text;
    EXPECT_NE(out.text.find("INS_ACC2OFFS_*"), std::string::npos);
}

TEST(CalibrationExport, TheDroppedCrossAxisTermsAreMeasuredNotGuessed) {
    // Cross-axis terms of 0.001-0.003 move readings by the largest singular
    // value of that part of S, about 0.0042 g: 4.1 mg at worst.
    const ExportedCalibration out = exportCalibration(ExportFormat::Px4, known());
    const std::string& caveat = out.caveats.at(0);
    const auto at = caveat.find("up to ");
    ASSERT_NE(at, std::string::npos);
    const double worst = std::stod(caveat.substr(at + 6));
    EXPECT_GT(worst, 3.5) << caveat;
    EXPECT_LT(worst, 5.0) << caveat;
    // Without them nothing is lost.
    CalibrationSummary diagonal = known();
    diagonal.model->S = Mat3(diagonal.model->S.diagonal().asDiagonal());
    EXPECT_NE(exportCalibration(ExportFormat::Px4, diagonal)
                  .caveats.at(0)
                  .find("up to 0.00 mg (rms 0.00 mg)"),
              std::string::npos);
}

TEST(CalibrationExport, Px4IsAQGroundControlParameterFile) {
    const ExportedCalibration out =
        perAxisExport(ExportFormat::Px4, {"CAL_ACC0_XOFF", "CAL_ACC0_YOFF", "CAL_ACC0_ZOFF",
                                          "CAL_ACC0_XSCALE", "CAL_ACC0_YSCALE", "CAL_ACC0_ZSCALE"});
    EXPECT_NE(out.text.find("# Vehicle-Id Component-Id Name Value Type\n"), std::string::npos);
    EXPECT_NE(out.text.find("# Caveat: PX4 applies CAL_ACC0_* only to the sensor whose device id "
                            "is CAL_ACC0_ID"),
              std::string::npos);
    EXPECT_NE(out.text.find("diagonal scale only"), std::string::npos);
}

// Issue 26: the thermal model as PX4's TC_A* parameters.  PX4 subtracts
// X0 + X1 dT + X2 dT^2 + X3 dT^3 at dT = clamp(T, TMIN, TMAX) - TREF: the same
// correction as accelcal's d(T), checked at temperatures in and beyond range.
TEST(CalibrationExport, Px4ThermalCompensationIsTheSameCorrection) {
    ThermalDrift d;
    d.referenceC = 25;
    d.minC = 20;
    d.maxC = 40;
    d.coefficients = {{{0.0049, 0}, {-0.0029, 0}, {0.0088, 2.5e-5}}};
    d.degree = {1, 1, 2};
    const ExportedCalibration out = exportPx4Thermal(d);
    std::map<std::string, std::pair<double, int>> params;
    std::istringstream in(out.text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream words(line);
        int vehicle = 0, component = 0, type = 0;
        std::string name;
        double value = 0;
        words >> vehicle >> component >> name >> value >> type;
        ASSERT_TRUE(words) << line;
        params[name] = {value, type};
    }
    EXPECT_EQ(params.size(), 19u);
    EXPECT_EQ(params["TC_A_ENABLE"], std::make_pair(1.0, 6));
    EXPECT_EQ(params["TC_A0_TREF"], std::make_pair(25.0, 9));
    EXPECT_EQ(params["TC_A0_TMIN"].first, 20);
    EXPECT_EQ(params["TC_A0_TMAX"].first, 40);
    for (double t : {10.0, 20.0, 25.0, 31.5, 40.0, 70.0}) {
        const double dt = std::clamp(t, 20.0, 40.0) - 25;
        for (int axis = 0; axis < 3; ++axis) {
            auto p = [&](int power) {
                return params["TC_A0_X" + std::to_string(power) + "_" + std::to_string(axis)].first;
            };
            const double px4 = p(0) + p(1) * dt + p(2) * dt * dt + p(3) * dt * dt * dt;
            EXPECT_NEAR(px4, d.offsetAt(t)[axis] - d.offsetAt(25)[axis], 1e-9) << t << axis;
        }
    }
    EXPECT_EQ(params["TC_A0_SCL_1"].first, 1);
    EXPECT_NE(out.text.find("TC_A0_ID"), std::string::npos);
    const auto json = px4ThermalParameters(d);
    EXPECT_EQ(json["TC_A0_X2_2"], 2.5e-5);
    EXPECT_EQ(json.size(), 19u);
}

// The whole of both files, byte for byte: they are read by other programs
// (and compared by people), so a change of their text is a change of this.
TEST(CalibrationExport, PerAxisFilesAreExactlyTheseBytes) {
    EXPECT_EQ(exportCalibration(ExportFormat::ArduPilot, known()).text,
              "# accelcal calibration 0123456789abcdef0123456789abcdef of mpu6050, made 2026-12-12 "
              "10:37:01 UTC, for ArduPilot (load with MAVProxy 'param load' or Mission Planner).\n"
              "# ArduPilot corrects a = INS_ACCSCAL * (v - INS_ACCOFFS) per axis: INS_ACCOFFS is "
              "accelcal's O\n"
              "# (m/s^2, subtracted: the same sign), INS_ACCSCAL is S's diagonal.\n"
              "# Caveat: ArduPilot scales each axis on its own (diagonal scale only): S's "
              "cross-axis terms are dropped, which moves readings by up to 4.13 mg (rms 3.06 mg) "
              "at |a| = g.\n"
              "# Caveat: the axes are the sensor's own (IIO x, y, z) and the offsets are in m/s^2 "
              "of V = counts x scale; ArduPilot applies these in the frame its driver reports, "
              "before the board rotation: map the axes if that frame is not the sensor's.\n"
              "# Caveat: for the second or third IMU the names are INS_ACC2OFFS_* / INS_ACC2SCAL_* "
              "and INS_ACC3OFFS_* / INS_ACC3SCAL_*.\n"
              "INS_ACCOFFS_X 0.05\n"
              "INS_ACCOFFS_Y -0.12\n"
              "INS_ACCOFFS_Z 0.31\n"
              "INS_ACCSCAL_X 1.01\n"
              "INS_ACCSCAL_Y 0.99\n"
              "INS_ACCSCAL_Z 1.005\n");
    EXPECT_EQ(exportCalibration(ExportFormat::Px4, known()).text,
              "# accelcal calibration 0123456789abcdef0123456789abcdef of mpu6050, made 2026-12-12 "
              "10:37:01 UTC, for PX4 (QGroundControl: Parameters > Tools > Load from file).\n"
              "# PX4 corrects a = R diag(CAL_ACC0_xSCALE) (v - CAL_ACC0_xOFF): xOFF is accelcal's "
              "O (m/s^2,\n"
              "# subtracted: the same sign), xSCALE is S's diagonal.\n"
              "# Caveat: PX4 scales each axis on its own (diagonal scale only): S's cross-axis "
              "terms are dropped, which moves readings by up to 4.13 mg (rms 3.06 mg) at |a| = g.\n"
              "# Caveat: the axes are the sensor's own (IIO x, y, z) and the offsets are in m/s^2 "
              "of V = counts x scale; PX4 applies these in the frame its driver reports, before "
              "the board rotation: map the axes if that frame is not the sensor's.\n"
              "# Caveat: PX4 applies CAL_ACC0_* only to the sensor whose device id is CAL_ACC0_ID: "
              "set that on the vehicle (it is not known here); CAL_ACC1_* for a second one.\n"
              "#\n"
              "# Vehicle-Id Component-Id Name Value Type\n"
              "1\t1\tCAL_ACC0_XOFF\t0.05\t9\n"
              "1\t1\tCAL_ACC0_YOFF\t-0.12\t9\n"
              "1\t1\tCAL_ACC0_ZOFF\t0.31\t9\n"
              "1\t1\tCAL_ACC0_XSCALE\t1.01\t9\n"
              "1\t1\tCAL_ACC0_YSCALE\t0.99\t9\n"
              "1\t1\tCAL_ACC0_ZSCALE\t1.005\t9\n");
}

TEST(CalibrationExport, ImuTkReadsBackAsTKEqualToSAndTheBias) {
    const CalibrationSummary c = known();
    const ExportedCalibration out = exportCalibration(ExportFormat::ImuTk, c);
    // As imu_tk's CalibratedTriad::load() reads it: 21 numbers, nothing else.
    std::istringstream in(out.text);
    Mat3 T, K;
    Vec3 B;
    for (int i = 0; i < 9; ++i)
        in >> T(i / 3, i % 3);
    for (int i = 0; i < 9; ++i)
        in >> K(i / 3, i % 3);
    for (int i = 0; i < 3; ++i)
        in >> B(i);
    ASSERT_TRUE(in);
    std::string extra;
    EXPECT_FALSE(in >> extra) << "more than 21 numbers: " << extra;
    EXPECT_TRUE(((T * K) - c.model->S).cwiseAbs().maxCoeff() < 1e-9) << T * K;
    EXPECT_TRUE((B - c.model->O).cwiseAbs().maxCoeff() < 1e-12);
    for (int i = 0; i < 3; ++i)
        EXPECT_EQ(T(i, i), 1.0);
    EXPECT_EQ(K(0, 1), 0.0);
    // The layout imu_tk's save() writes: rows, a blank line between blocks.
    EXPECT_EQ(out.text.substr(0, out.text.find('\n')), "1 0.00202020202 -0.000995024876")
        << out.text;
    EXPECT_FALSE(out.caveatsInText);
    ASSERT_EQ(out.caveats.size(), 2u);
    EXPECT_NE(out.caveats[1].find("feed imu_tk readings in m/s^2, not raw counts"),
              std::string::npos);
}

} // namespace
} // namespace accel::cli
