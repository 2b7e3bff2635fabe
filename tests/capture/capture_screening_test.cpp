// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>

#include <gtest/gtest.h>

#include "base/units.h"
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

// Why the screening refused a pose: a failure, and "", when it took it.
std::string refusal(const std::expected<ScreenedPose, PoseRejection>& screened) {
    EXPECT_FALSE(screened) << "the pose was accepted";
    return screened ? std::string() : screened.error().reason;
}

TEST(Screening, ScreeningDropsAndCountsInvalidSamples) {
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
    EXPECT_NEAR(screened->mean.norm(), kStandardGravity, 0.6);
}

TEST(Screening, ScreeningRejectsAPoseOfMostlyGarbage) {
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

TEST(Screening, ScreeningRejectsAPoseWithoutSamples) {
    const auto screened = screen(test::rawPose("empty", {}));
    ASSERT_FALSE(screened);
    EXPECT_EQ(screened.error().reason, "no samples");
}

TEST(Screening, ScreeningRejectsSaturation) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    // Over full scale: the axis sits at the rail, dipping below it now and then.
    for (size_t i = 0; i < pose.counts.size(); ++i)
        pose.counts[i][2] = i % 5 ? 32767 : 32766;
    const std::string why = refusal(screen(pose));
    EXPECT_NE(why.find("axis z is saturated"), std::string::npos) << why;
}

TEST(Screening, ScreeningRejectsAStuckAxis) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    for (auto& c : pose.counts)
        c[0] = 117;
    const std::string why = refusal(screen(pose));
    EXPECT_NE(why.find("axis x is stuck at 117"), std::string::npos) << why;
}

TEST(Screening, ScreeningRejectsMotion) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 3);
    test::addSettling(samples, 600, 9);
    const std::string why = refusal(screen(test::rawPose("p", samples)));
    EXPECT_NE(why.find("never still"), std::string::npos) << why;
}

// Issue 13: a repeated orientation is a measurement, kept and grouped.
TEST(Screening, ScreeningKeepsRepeatedPosesAndGroupsThem) {
    SimulatedMpu6050 sensor(SensorOptions{});
    Capture capture;
    capture.scale = kScale;
    capture.rateHz = 50;
    capture.poses = {stillPose(sensor, Vec3(0, 0, 1)), stillPose(sensor, Vec3(1, 0, 0)),
                     stillPose(sensor, Vec3(0.05, 0, 1))};
    capture.poses[0].label = "+Z up";
    capture.poses[2].label = "-Z up"; // mislabelled: the data says +Z again
    const auto result = screenCapture(capture, ScreeningOptions{});
    ASSERT_EQ(result.accepted.size(), 3u);
    EXPECT_TRUE(result.rejections.empty());
    EXPECT_EQ(result.distinct, 2u);
    EXPECT_EQ(result.accepted[2].group, result.accepted[0].group);
    EXPECT_EQ(result.accepted[2].repeatOf, 1u);
    EXPECT_EQ(result.accepted[1].repeatOf, 0u);
}

// Issue 13: "only 2 of 2 samples are valid (0 non-numeric ...)" contradicted itself.
TEST(Screening, TooFewSamplesSaysSoWithoutClaimingInvalidOnes) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    pose.counts.resize(2);
    const std::string why = refusal(screenPose(pose, 1, kScale, 50, ScreeningOptions{}));
    EXPECT_NE(why.find("only 2 valid samples: a pose needs at least 20"), std::string::npos) << why;
    EXPECT_EQ(why.find("of 2"), std::string::npos) << why;
    EXPECT_EQ(why.find(" 0 "), std::string::npos) << why;
}

TEST(Screening, DroppedSamplesAreCountedByKind) {
    SimulatedMpu6050 sensor(SensorOptions{});
    RawPose pose = stillPose(sensor, Vec3(0, 0, 1));
    pose.counts.resize(10);
    pose.counts[0][1] = std::nan("");
    pose.counts[1][2] = 40000;
    pose.malformed = 12;
    const std::string why = refusal(screenPose(pose, 1, kScale, 50, ScreeningOptions{}));
    EXPECT_NE(why.find("only 8 of 22 samples are valid (1 not numbers, 1 not "
                       "integers within int16, 12 malformed rows"),
              std::string::npos)
        << why;
}

std::vector<Vec3> faces() {
    return {Vec3(0, 0, 1),  Vec3(0, 0, -1), Vec3(1, 0, 0),
            Vec3(-1, 0, 0), Vec3(0, 1, 0),  Vec3(0, -1, 0)};
}

TEST(Screening, DesignWithoutTiltDoesNotSpan) {
    // Three more orientations, 9 degrees off a face: distinct, but no tilt.
    // A perfect sensor would determine the cross terms from them
    // (conditioning 10), so the geometry alone does not reject it...
    auto design = faces();
    const double off = std::tan(9 * M_PI / 180);
    for (const Vec3& nearFace : {Vec3(1, off, 0), Vec3(0, 1, off), Vec3(off, 0, 1)})
        design.push_back(nearFace * 9.8);
    std::string warning;
    EXPECT_FALSE(checkDesignSpans(design, &warning));
    EXPECT_NE(warning.find("no tilted pose"), std::string::npos) << warning;
    // ...while faces with the three offsets in one axis pair do not.
    design.resize(6);
    for (double deg : {9.0, 18.0, -9.0})
        design.push_back(Vec3(1, std::tan(deg * M_PI / 180), 0));
    const auto reason = checkDesignSpans(design);
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("no tilted pose"), std::string::npos) << *reason;
}

TEST(Screening, DesignWithTiltsInOnePlaneDoesNotSpan) {
    auto design = faces();
    for (double deg : {30.0, 45.0, 60.0})
        design.push_back(Vec3(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180), 0));
    const auto reason = checkDesignSpans(design);
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("x-y plane"), std::string::npos) << *reason;
}

TEST(Screening, RepeatsDoNotCountAsDistinctOrientations) {
    auto design = faces();
    for (const Vec3& repeat : {Vec3(0, 0, 1.001), Vec3(0.999, 0, 0), Vec3(0, -1.002, 0)})
        design.push_back(repeat);
    const auto reason = checkDesignSpans(design);
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("only 6 distinct orientations among 9 usable poses"), std::string::npos)
        << *reason;
}

TEST(Screening, DesignWithTooFewPosesDoesNotSpan) {
    const auto reason = checkDesignSpans(faces());
    ASSERT_TRUE(reason);
    EXPECT_NE(reason->find("only 6 usable poses"), std::string::npos) << *reason;
}

TEST(Screening, PaperDesignSpans) {
    std::vector<Vec3> design;
    for (const PoseSpec& pose : poseDesign(9))
        design.push_back(pose.direction);
    EXPECT_FALSE(checkDesignSpans(design));
}

} // namespace
} // namespace accel
