// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "capture/calibrate.h"
#include "capture/screening.h"
#include "test_poses.h"

namespace accel {
namespace {

using test::SensorOptions;
using test::SimulatedMpu6050;

constexpr double kScale = 0.000598;

RawPose stillPose(SimulatedMpu6050& sensor, const Vec3& direction, double seconds = 3) {
    return test::rawPose("p", sensor.pose(direction, seconds));
}

std::expected<ScreenedPose, PoseRejection> screen(const RawPose& pose) {
    return screenPose(pose, 4, kScale, 50, ScreeningOptions{});
}

TEST(Unit, ScreeningDropsAndCountsInvalidSamples) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    pose.counts[3][0] = std::nan("");
    pose.counts[9][1] = 40000; // outside int16
    pose.counts[20][2] = 12.5; // not a count
    pose.counts[30][2] = -1e300;
    const auto screened = screen(pose);
    ASSERT_TRUE(screened) << screened.error().reason;
    EXPECT_EQ(screened->dropped, 4u);
    EXPECT_EQ(screened->total, 150u);
    EXPECT_EQ(screened->pose, 4u);
    EXPECT_NEAR(screened->mean.norm(), 9.80665, 0.6);
}

TEST(Unit, ScreeningRejectsAPoseOfMostlyGarbage) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    for (size_t i = 0; i < 100; ++i)
        pose.counts[i][1] = std::nan("");
    const auto screened = screen(pose);
    ASSERT_FALSE(screened);
    EXPECT_EQ(screened.error().pose, 4u);
    EXPECT_NE(screened.error().reason.find("only 50 of 150 samples are valid"), std::string::npos)
        << screened.error().reason;
}

TEST(Unit, ScreeningRejectsSaturation) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    // Over full scale: the axis sits at the rail, dipping below it now and then.
    for (size_t i = 0; i < pose.counts.size(); ++i)
        pose.counts[i][2] = i % 5 ? 32767 : 32766;
    const auto screened = screen(pose);
    ASSERT_FALSE(screened);
    EXPECT_NE(screened.error().reason.find("axis z is saturated"), std::string::npos)
        << screened.error().reason;
}

TEST(Unit, ScreeningRejectsAStuckAxis) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    for (auto& c : pose.counts)
        c[0] = 117;
    const auto screened = screen(pose);
    ASSERT_FALSE(screened);
    EXPECT_NE(screened.error().reason.find("axis x is stuck at 117"), std::string::npos)
        << screened.error().reason;
}

TEST(Unit, ScreeningRejectsMotion) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 3);
    test::addSettling(samples, 600, 9);
    const auto screened = screen(test::rawPose("p", samples));
    ASSERT_FALSE(screened);
    EXPECT_NE(screened.error().reason.find("never still"), std::string::npos)
        << screened.error().reason;
}

TEST(Unit, ScreeningRejectsDuplicatePosesNamingBoth) {
    SimulatedMpu6050 sensor(SensorOptions{});
    Capture capture;
    capture.scale = kScale;
    capture.rateHz = 50;
    capture.poses = {stillPose(sensor, Vec3(0, 0, 1)), stillPose(sensor, Vec3(1, 0, 0)),
                     stillPose(sensor, Vec3(0.05, 0, 1))};
    capture.poses[0].label = "+Z up";
    capture.poses[2].label = "-Z up"; // mislabelled: the data says +Z again
    const auto result = screenCapture(capture, ScreeningOptions{});
    EXPECT_EQ(result.accepted.size(), 2u);
    ASSERT_EQ(result.rejections.size(), 1u);
    EXPECT_EQ(result.rejections[0].pose, 3u);
    EXPECT_EQ(result.rejections[0].label, "-Z up");
    EXPECT_NE(result.rejections[0].reason.find("repeats pose 1 (+Z up)"), std::string::npos)
        << result.rejections[0].reason;
}

std::vector<Vec3> faces() {
    return {Vec3(0, 0, 1),  Vec3(0, 0, -1), Vec3(1, 0, 0),
            Vec3(-1, 0, 0), Vec3(0, 1, 0),  Vec3(0, -1, 0)};
}

TEST(Unit, DesignWithoutTiltDoesNotSpan) {
    auto design = faces();
    for (const Vec3& nearFace : {Vec3(1, 0.03, 0), Vec3(0, 1, 0.03), Vec3(0.03, 0, 1)})
        design.push_back(nearFace * 9.8);
    const auto reason = checkDesignSpans(design);
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("no tilted pose"), std::string::npos) << *reason;
}

TEST(Unit, DesignWithTiltsInOnePlaneDoesNotSpan) {
    auto design = faces();
    for (double deg : {30.0, 45.0, 60.0})
        design.push_back(Vec3(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180), 0));
    const auto reason = checkDesignSpans(design);
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("x-y plane"), std::string::npos) << *reason;
}

TEST(Unit, DesignWithTooFewPosesDoesNotSpan) {
    const auto reason = checkDesignSpans(faces());
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("only 6 usable poses"), std::string::npos) << *reason;
}

TEST(Unit, PaperDesignSpans) {
    std::vector<Vec3> design;
    for (const PoseSpec& pose : poseDesign(9))
        design.push_back(pose.direction);
    EXPECT_FALSE(checkDesignSpans(design));
}

} // namespace
} // namespace accel
