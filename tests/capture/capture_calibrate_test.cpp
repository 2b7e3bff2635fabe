// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "capture/calibrate.h"
#include "fit/gravity.h"
#include "support/held_out.h"
#include "test_poses.h"

namespace accel {
namespace {

using test::kMg;
using test::SensorOptions;
using test::SimulatedMpu6050;

TEST(Calibrate, CalibrateRecoversTheSimulatedSensorFromNinePoses) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 11});
    const Capture capture = test::simulatedCapture(sensor, 9, 3.0, true);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();

    EXPECT_EQ(report->poses.size(), 9u);
    EXPECT_EQ(report->gravitySource, GravitySource::Capture);
    const auto truth = sensor.truth();
    EXPECT_LT((report->fit.model.S - truth.S).cwiseAbs().maxCoeff(), 2e-3);
    EXPECT_LT((report->fit.model.O - truth.O).cwiseAbs().maxCoeff(), 0.01);
    const auto heldOut =
        test::heldOutError(report->fit.model, sensor, test::randomOrientations(200, 5));
    EXPECT_LT(heldOut.rmsMg, 1.0);
    // The settling of each pose was dropped: every pose averages < 3 s.
    for (const PoseSummary& pose : report->poses) {
        EXPECT_LT(pose.count, pose.total);
        EXPECT_GE(pose.count, 100u);
    }
    // Nine poses: no accuracy claim, and it says so.
    EXPECT_FALSE(report->fit.leaveOneOutRms);
    EXPECT_TRUE(std::any_of(report->warnings.begin(), report->warnings.end(),
                            [](const std::string& w) { return w.find("nine poses") == 0; }));
    ASSERT_TRUE(report->sixPosition);
    ASSERT_TRUE(report->sixPositionRms);
    EXPECT_GT(*report->sixPositionRms, report->fit.residualRms);
}

TEST(Calibrate, CalibrateReportsThePosesTemperature) {
    SensorOptions options{.seed = 12};
    options.thermal = test::ThermalOptions::warmup(1, 60);
    SimulatedMpu6050 sensor(options);
    const Capture capture = test::simulatedCapture(sensor, 9, 3.0);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    ASSERT_TRUE(report->temperatureC && report->temperatureSpreadC && report->thermalBias);
    // 27 s of a 1 degC warm-up with tau 60 s: pose means 25.02 to 25.35 degC,
    // up to 0.3 mg of drift: under the 1 mg a nine-pose fit is held to.
    const double first = *capture.poses.front().temperatureC;
    const double last = *capture.poses.back().temperatureC;
    EXPECT_NEAR(first, 25 + 1 * (1 - std::exp(-1.5 / 60)), 0.01);
    EXPECT_NEAR(*report->temperatureSpreadC, last - first, 1e-12);
    EXPECT_NEAR(*report->thermalBias, 0.9 * (last - first) * kMilliG, 1e-12);
    EXPECT_GT(*report->temperatureC, first);
    EXPECT_LT(*report->temperatureC, last);

    Capture without = capture;
    for (RawPose& pose : without.poses)
        pose.temperatureC.reset();
    const auto older = calibrate(without, CalibrateOptions{});
    ASSERT_TRUE(older);
    EXPECT_FALSE(older->temperatureC);
    EXPECT_FALSE(older->temperatureSpreadC);
}

TEST(Calibrate, CalibrateRefusesPosesTheWarmUpBiasedBeyondTheStatedAccuracy) {
    // 15 degC of warm-up, tau 60 s: the poses spread by 4.8 degC, up to
    // 4.3 mg of drift against the 1 mg a nine-pose fit is held to.
    SensorOptions options{.seed = 12};
    options.thermal = test::ThermalOptions::warmup(15, 60);
    SimulatedMpu6050 sensor(options);
    const auto refused = calibrate(test::simulatedCapture(sensor, 9, 3.0), CalibrateOptions{});
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().reason.find("the die temperature changed by 4.8"), std::string::npos)
        << refused.error().reason;
    EXPECT_NE(refused.error().reason.find("let the board warm up"), std::string::npos);

    // Eighteen poses state their own accuracy (leave-one-out): the rule
    // compares with it.  A board warmed up (steady at 40 degC) passes.
    SensorOptions warm = SensorOptions::realistic(12);
    warm.thermal = test::ThermalOptions::warmup(0, 60);
    warm.thermal.ambientC = 40;
    SimulatedMpu6050 settled(warm);
    const auto report = calibrate(test::simulatedCapture(settled, 18, 2.0), CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    ASSERT_TRUE(report->fit.leaveOneOutRms && report->thermalBias);
    EXPECT_LT(*report->thermalBias, *report->fit.leaveOneOutRms);
}

TEST(Calibrate, CalibrateWithEighteenPosesEstimatesItsOwnError) {
    SimulatedMpu6050 sensor(SensorOptions::realistic(12));
    const Capture capture = test::simulatedCapture(sensor, 18, 3.0);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    ASSERT_TRUE(report->fit.leaveOneOutRms);
    const double looMg = *report->fit.leaveOneOutRms / kMg;
    const std::vector<Vec3> orientations = test::randomOrientations(200, 6);
    const double heldOutMg = test::heldOutError(report->fit.model, sensor, orientations).rmsMg;
    EXPECT_LT(heldOutMg, 2.5);
    // The leave-one-out estimate is an honest guess of the held-out error.
    const double ratio = looMg / heldOutMg;
    EXPECT_LT(ratio, 3.0);
    EXPECT_GT(ratio, 1 / 3.0);
    ASSERT_TRUE(report->fit.leaveOneOutExpectedRms);
    const double expected = *report->fit.leaveOneOutExpectedRms / kMg / heldOutMg;
    EXPECT_LT(expected, 2.0);
    EXPECT_GT(expected, 0.5);
}

// The fit of `clean`, whatever was added to its poses and dropped again.
void expectTheCleanFit(const CalibrationReport& report, const Capture& clean) {
    const auto reference = calibrate(clean, CalibrateOptions{});
    ASSERT_TRUE(reference);
    EXPECT_LT((report.fit.model.O - reference->fit.model.O).cwiseAbs().maxCoeff(), 0.2 * kMg);
}

// Issue 26: a handful of samples no sensor can give (a corrupted line, a
// value 10^4 times the others) are evidence of a broken line, not of the
// sensor: dropped and counted, and the capture fits.
TEST(Calibrate, AFewAbsurdSamplesAreDroppedCountedAndTheCaptureFits) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 26});
    const Capture clean = test::simulatedCapture(sensor, 12, 3.0);
    Capture capture = clean;
    for (RawPose& pose : capture.poses)
        for (size_t i : {10u, 50u, 90u})
            for (double& v : pose.counts[i])
                v *= 1e4;
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    expectTheCleanFit(*report, clean);
    for (const PoseSummary& pose : report->poses) {
        EXPECT_EQ(pose.dropped, 3u) << pose.label;
        EXPECT_EQ(pose.droppedWhy, "3 not integers within int16") << pose.label;
    }
    const auto json = reportToJson(*report);
    EXPECT_EQ(json["poses"][0]["dropped"], 3);
    EXPECT_EQ(json["poses"][0]["dropped_why"], "3 not integers within int16");
    EXPECT_TRUE(
        std::any_of(report->warnings.begin(), report->warnings.end(), [](const std::string& w) {
            return w.find("dropped 3 invalid samples (3 not integers") != std::string::npos;
        }));
}

TEST(Calibrate, GrossOutliersWithinInt16AreDroppedByMedianAndMad) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 27});
    const Capture clean = test::simulatedCapture(sensor, 12, 3.0);
    Capture capture = clean;
    // Within int16 but two g from where the board rests: no still board reads it.
    for (RawPose& pose : capture.poses)
        for (size_t i : {20u, 80u}) {
            const double x = pose.counts[i][0];
            pose.counts[i][0] = x > 0 ? x - 32000 : x + 32000;
        }
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    expectTheCleanFit(*report, clean);
    for (const PoseSummary& pose : report->poses) {
        EXPECT_EQ(pose.dropped, 2u) << pose.label;
        EXPECT_NE(pose.droppedWhy.find("2 gross outliers"), std::string::npos) << pose.droppedWhy;
    }
    // The settling of a hand letting go is motion, not outliers: nothing dropped.
    const Capture settling = test::simulatedCapture(sensor, 12, 3.0, true);
    const auto settled = calibrate(settling, CalibrateOptions{});
    ASSERT_TRUE(settled) << failureToJson(settled.error()).dump();
    for (const PoseSummary& pose : settled->poses)
        EXPECT_EQ(pose.dropped, 0u) << pose.label;
}

TEST(Calibrate, CalibrateNeverTrustsPoseLabels) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 13});
    Capture capture = test::simulatedCapture(sensor, 9, 3.0);
    const auto straight = calibrate(capture, CalibrateOptions{});
    std::reverse(capture.poses.begin(), capture.poses.end());
    for (RawPose& pose : capture.poses)
        pose.label = "+Z up";
    const auto shuffled = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(straight);
    ASSERT_TRUE(shuffled) << failureToJson(shuffled.error()).dump();
    EXPECT_LT((straight->fit.model.S - shuffled->fit.model.S).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((straight->fit.model.O - shuffled->fit.model.O).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Calibrate, CalibrateGravityComesFromTheOptionThenTheCaptureThenWarnedDefault) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 14, .gravity = 9.7925});
    Capture capture = test::simulatedCapture(sensor, 9, 2.0);
    CalibrateOptions options;
    options.gravity.value = 9.80;
    auto report = calibrate(capture, options);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, 9.80);
    EXPECT_EQ(report->gravitySource, GravitySource::Option);

    report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, 9.7925);

    capture.gravity.reset();
    options = {};
    options.gravity.latitudeDeg = 45;
    report = calibrate(capture, options);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravitySource, GravitySource::Location);
    EXPECT_NEAR(report->gravity, 9.8062, 1e-3);

    report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, kStandardGravity);
    EXPECT_EQ(report->gravitySource, GravitySource::Default);
    EXPECT_NE(report->warnings[0].find("9.80665"), std::string::npos);
    EXPECT_EQ(reportToJson(*report)["g_source"], "default");

    options = {};
    options.gravity.value = 1.0; // g in g, not m/s^2
    const auto refused = calibrate(capture, options);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().reason.find("not a local gravity"), std::string::npos);
}

TEST(Calibrate, CalibrateFailsNamingEveryRejectedPose) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 15});
    Capture capture = test::simulatedCapture(sensor, 9, 3.0);
    for (auto& c : capture.poses[2].counts)
        c[1] = 5;
    auto moving = sensor.pose(Vec3(0, 0, 1), 3);
    test::addSettling(moving, 1000, 3);
    capture.poses[5] = test::rawPose(capture.poses[5].label, moving);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_FALSE(report);
    EXPECT_EQ(report.error().reason, "2 of 9 poses rejected");
    ASSERT_EQ(report.error().rejections.size(), 2u);
    EXPECT_EQ(report.error().rejections[0].pose, 3u);
    EXPECT_EQ(report.error().rejections[0].label, "+X up");
    EXPECT_NE(report.error().rejections[0].reason.find("stuck"), std::string::npos);
    EXPECT_EQ(report.error().rejections[1].pose, 6u);
    EXPECT_NE(report.error().rejections[1].reason.find("never still"), std::string::npos);

    const auto json = failureToJson(report.error());
    EXPECT_EQ(json["status"], "rejected");
    EXPECT_EQ(json["rejections"][1]["pose"], 6);
    EXPECT_EQ(json["rejections"][0]["label"], "+X up");
}

TEST(Calibrate, CalibrateDropsRejectedPosesWhenAskedAndEnoughRemain) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 16});
    Capture capture = test::simulatedCapture(sensor, 12, 2.0);
    for (auto& c : capture.poses[0].counts)
        c[2] = 32767;
    CalibrateOptions options;
    options.dropRejectedPoses = true;
    const auto report = calibrate(capture, options);
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->poses.size(), 11u);
    ASSERT_EQ(report->rejections.size(), 1u);
    EXPECT_EQ(report->rejections[0].pose, 1u);
    EXPECT_EQ(reportToJson(*report)["rejections"][0]["pose"], 1);
}

TEST(Calibrate, CalibrateRejectsADesignThatDoesNotSpan) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 17});
    Capture capture = test::simulatedCapture(sensor, 9, 2.0);
    // Replace the three tilts with tilts in the x-y plane only.
    for (size_t i = 6; i < 9; ++i) {
        const double deg = 30.0 + 15.0 * static_cast<double>(i - 6);
        capture.poses[i] = test::rawPose(
            "tilt",
            sensor.pose(Vec3(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180), 0), 2.0));
    }
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_FALSE(report);
    EXPECT_NE(report.error().reason.find("x-y plane"), std::string::npos) << report.error().reason;
}

// Nine poses of one simulated sensor, calibrated with a scale `factor` times
// the true one.
auto calibrateWithScaleOff(double factor) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 18});
    Capture capture = test::simulatedCapture(sensor, 9, 2.0);
    capture.scale *= factor;
    return calibrate(capture, CalibrateOptions{});
}

TEST(Calibrate, CalibrateRejectsAnImplausibleSensor) {
    // A scale 15 % off: |V| is near enough g to fit, but S is outside any
    // MPU6050's tolerance.
    const auto report = calibrateWithScaleOff(1.15);
    ASSERT_FALSE(report);
    EXPECT_NE(report.error().reason.find("implausible"), std::string::npos)
        << report.error().reason;
}

// Issue 13: a wrong unit gave one line per pose and never said why.
TEST(Calibrate, AWrongScaleGivesOneReasonNamingTheOption) {
    // The +-4 g value at +-2 g: every reading is twice g.
    const auto report = calibrateWithScaleOff(2);
    ASSERT_FALSE(report);
    EXPECT_TRUE(report.error().rejections.empty());
    EXPECT_NE(report.error().reason.find("not gravity"), std::string::npos)
        << report.error().reason;
    EXPECT_NE(report.error().reason.find("pass --scale"), std::string::npos)
        << report.error().reason;
}

// The same capture written in g, or offset-binary, or stated wrongly.
Capture inUnits(const Capture& counts, CaptureUnits units, double offset = 0) {
    Capture out = counts;
    out.units = units;
    out.unitsStated = false;
    for (RawPose& pose : out.poses)
        for (auto& c : pose.counts)
            for (double& v : c)
                v = units == CaptureUnits::G                  ? v * counts.scale / kStandardGravity
                    : units == CaptureUnits::MetresPerSecond2 ? v * counts.scale
                                                              : v + offset;
    return out;
}

TEST(Calibrate, UnitsAreDetectedAndSaid) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 21});
    const Capture counts = test::simulatedCapture(sensor, 12, 2.0);
    const auto reference = calibrate(counts, CalibrateOptions{});
    ASSERT_TRUE(reference);
    for (auto units : {CaptureUnits::G, CaptureUnits::MetresPerSecond2}) {
        const auto report = calibrate(inUnits(counts, units), CalibrateOptions{});
        ASSERT_TRUE(report) << report.error().reason;
        EXPECT_EQ(report->units, units);
        EXPECT_LT((report->fit.model.S - reference->fit.model.S).norm(), 1e-6);
        EXPECT_LT((report->fit.model.O - reference->fit.model.O).norm(), 1e-6);
        const bool said = std::any_of(
            report->warnings.begin(), report->warnings.end(), [&](const std::string& w) {
                return w.find(std::string("taken as ") + captureUnitsName(units)) !=
                       std::string::npos;
            });
        EXPECT_TRUE(said);
    }
}

TEST(Calibrate, OffsetBinaryCountsNeedTheOffsetAndSaySo) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 22});
    const Capture counts = test::simulatedCapture(sensor, 12, 2.0);
    Capture shifted = inUnits(counts, CaptureUnits::Counts, 32768);
    shifted.unitsStated = true; // a file that says counts, but not the offset
    const auto refused = calibrate(shifted, CalibrateOptions{});
    ASSERT_FALSE(refused);
    EXPECT_TRUE(refused.error().rejections.empty());
    EXPECT_NE(refused.error().reason.find("pass --count-offset 32768"), std::string::npos)
        << refused.error().reason;
    CalibrateOptions options;
    options.countOffset = 32768;
    const auto report = calibrate(shifted, options);
    ASSERT_TRUE(report) << report.error().reason;
    EXPECT_EQ(report->countOffset, 32768);
}

TEST(Calibrate, AStatedUnitThatIsWrongNamesTheRightOne) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 23});
    const Capture inG = inUnits(test::simulatedCapture(sensor, 9, 2.0), CaptureUnits::G);
    CalibrateOptions options;
    options.units = CaptureUnits::MetresPerSecond2;
    const auto report = calibrate(inG, options);
    ASSERT_FALSE(report);
    EXPECT_TRUE(report.error().rejections.empty());
    EXPECT_NE(report.error().reason.find("look like g; pass --units g"), std::string::npos)
        << report.error().reason;
}

// Two seconds of each of `poses`, in order, on the simulated sensor: a
// capture at 50 Hz with the nominal +-2 g scale.
Capture captureOfPoses(SimulatedMpu6050& sensor, const std::vector<PoseSpec>& poses) {
    Capture capture;
    capture.scale = kMpu6050Scale2g;
    capture.rateHz = 50;
    for (const PoseSpec& pose : poses)
        capture.poses.push_back(test::rawPose(pose.label, sensor.pose(pose.direction, 2.0)));
    return capture;
}

// Issue 13: a 30-pose capture (faces repeated 3-4 times, 12 tilts) was
// thrown away as "10 of 30 poses rejected ... repeats pose 1".
TEST(Calibrate, ThirtyPoseCaptureWithRepeatsIsFitted) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 24});
    const auto design = poseDesign(18);
    // Six faces four times (the last two three times), then the 12 edges.
    std::vector<PoseSpec> poses;
    for (int round = 0; round < 4; ++round)
        for (int face = 0; face < (round < 3 ? 6 : 0); ++face)
            poses.push_back(design[face]);
    poses.insert(poses.end(), design.begin() + 6, design.end());
    Capture capture = captureOfPoses(sensor, poses);
    capture.gravity = sensor.options().gravity;
    ASSERT_EQ(capture.poses.size(), 30u);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->poses.size(), 30u);
    EXPECT_EQ(report->distinct, 18u);
    EXPECT_EQ(report->repeats, 12u);
    EXPECT_TRUE(report->rejections.empty());
    ASSERT_TRUE(report->repeatSpread);
    EXPECT_LT(*report->repeatSpread, 1.0 * kMilliG);
    ASSERT_TRUE(report->fit.leaveOneOutRms);
    EXPECT_LT(*report->fit.leaveOneOutRms, 2.0 * kMilliG);
    EXPECT_EQ(report->poses[6].repeatOf, 1u);
}

// Issue 13: an over-determined 12-pose capture with two poses 6.5 degrees
// apart was refused as a "duplicate".
TEST(Calibrate, TwelvePosesWithTwoCloseOnesAreAccepted) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 25});
    auto design = poseDesign(12);
    // The last tilt turned to 6.5 degrees from the first.
    design[11].direction = Eigen::AngleAxisd(6.5 * M_PI / 180, Vec3::UnitZ()) * design[6].direction;
    const Capture capture = captureOfPoses(sensor, design);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->poses.size(), 12u);
    EXPECT_EQ(report->repeats, 1u);
    EXPECT_EQ(report->poses[11].repeatOf, 7u);
}

TEST(Calibrate, MeansAreFittedWithAWarning) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 26});
    const Capture counts = test::simulatedCapture(sensor, 12, 2.0);
    std::string text = "ax,ay,az\n";
    for (const RawPose& pose : counts.poses) {
        Vec3 mean = Vec3::Zero();
        for (const auto& c : pose.counts)
            mean += Vec3(c[0], c[1], c[2]);
        mean *= counts.scale / kStandardGravity / static_cast<double>(pose.counts.size());
        text += fmt::format("{},{},{}\n", mean[0], mean[1], mean[2]);
    }
    const auto means = parseMeans(text);
    ASSERT_TRUE(means);
    const auto report = calibrate(*means, CalibrateOptions{});
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->units, CaptureUnits::G);
    EXPECT_TRUE(
        std::any_of(report->warnings.begin(), report->warnings.end(),
                    [](const std::string& w) { return w.find("stillness") != std::string::npos; }));
    ASSERT_TRUE(report->fit.leaveOneOutRms);
    EXPECT_LT(*report->fit.leaveOneOutRms, 2.0 * kMilliG);
}

TEST(Calibrate, ReportJsonCarriesTheContractKeys) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 19});
    const Capture capture = test::simulatedCapture(sensor, 12, 2.0);
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report);
    const auto json = reportToJson(*report);
    EXPECT_EQ(json["status"], "ok");
    ASSERT_EQ(json["S"].size(), 3u);
    EXPECT_EQ(json["S"][0].size(), 3u);
    EXPECT_EQ(json["S"][1][2], report->fit.model.S(1, 2));
    EXPECT_EQ(json["O"][2], report->fit.model.O[2]);
    for (const char* key :
         {"scale", "g", "g_source", "frame", "residual_rms", "iterations", "converged",
          "conditioning", "fit_conditioning", "loo_rms", "loo_max", "loo_expected_rms",
          "six_position", "six_position_rms", "poses", "warnings", "rejections"})
        EXPECT_TRUE(json.contains(key)) << key;
    ASSERT_EQ(json["poses"].size(), 12u);
    for (const char* key :
         {"pose", "label", "mean", "std", "count", "dropped", "total", "residual"})
        EXPECT_TRUE(json["poses"][0].contains(key)) << key;
    EXPECT_EQ(json["poses"][11]["label"], poseDesign(12)[11].label);
}

TEST(Calibrate, CalibrateRefusesACaptureWithoutScaleOrPoses) {
    Capture capture;
    EXPECT_NE(calibrate(capture, {}).error().reason.find("scale"), std::string::npos);
    capture.scale = 0.000598;
    EXPECT_NE(calibrate(capture, {}).error().reason.find("no poses"), std::string::npos);
}

} // namespace
} // namespace accel
