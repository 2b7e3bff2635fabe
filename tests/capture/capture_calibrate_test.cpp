// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>

#include <gtest/gtest.h>

#include "capture/calibrate.h"
#include "support/held_out.h"
#include "test_poses.h"

namespace accel {
namespace {

using test::kMg;
using test::SensorOptions;
using test::SimulatedMpu6050;

TEST(Unit, CalibrateRecoversTheSimulatedSensorFromNinePoses) {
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

TEST(Unit, CalibrateWithEighteenPosesEstimatesItsOwnError) {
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

TEST(Unit, CalibrateNeverTrustsPoseLabels) {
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

TEST(Unit, CalibrateGravityComesFromTheOptionThenTheCaptureThenWarnedDefault) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 14, .gravity = 9.7925});
    Capture capture = test::simulatedCapture(sensor, 9, 2.0);
    CalibrateOptions options;
    options.gravity = 9.80;
    auto report = calibrate(capture, options);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, 9.80);
    EXPECT_EQ(report->gravitySource, GravitySource::Option);

    report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, 9.7925);

    capture.gravity.reset();
    options = {};
    options.latitudeDeg = 45;
    report = calibrate(capture, options);
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravitySource, GravitySource::Location);
    EXPECT_NEAR(report->gravity, 9.8062, 1e-3);

    report = calibrate(capture, CalibrateOptions{});
    ASSERT_TRUE(report);
    EXPECT_EQ(report->gravity, 9.80665);
    EXPECT_EQ(report->gravitySource, GravitySource::Default);
    EXPECT_NE(report->warnings[0].find("9.80665"), std::string::npos);
    EXPECT_EQ(reportToJson(*report)["g_source"], "default");

    options = {};
    options.gravity = 1.0; // g in g, not m/s^2
    const auto refused = calibrate(capture, options);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().reason.find("not a local gravity"), std::string::npos);
}

TEST(Unit, CalibrateFailsNamingEveryRejectedPose) {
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

TEST(Unit, CalibrateDropsRejectedPosesWhenAskedAndEnoughRemain) {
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

TEST(Unit, CalibrateRejectsADesignThatDoesNotSpan) {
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

TEST(Unit, CalibrateRejectsAnImplausibleSensor) {
    // A capture made with the wrong scale (the +-4 g value at +-2 g): the fit
    // succeeds, but S is twice off the datasheet.
    SimulatedMpu6050 sensor(SensorOptions{.seed = 18});
    Capture capture = test::simulatedCapture(sensor, 9, 2.0);
    capture.scale *= 2;
    const auto report = calibrate(capture, CalibrateOptions{});
    ASSERT_FALSE(report);
    EXPECT_NE(report.error().reason.find("implausible"), std::string::npos)
        << report.error().reason;
}

TEST(Unit, ReportJsonCarriesTheContractKeys) {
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

TEST(Unit, CalibrateRefusesACaptureWithoutScaleOrPoses) {
    Capture capture;
    EXPECT_NE(calibrate(capture, {}).error().reason.find("scale"), std::string::npos);
    capture.scale = 0.000598;
    EXPECT_NE(calibrate(capture, {}).error().reason.find("no poses"), std::string::npos);
}

} // namespace
} // namespace accel
