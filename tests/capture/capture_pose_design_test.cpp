// SPDX-License-Identifier: LGPL-2.1-or-later
#include <set>

#include <gtest/gtest.h>

#include "capture/pose_design.h"
#include "fit/design.h"

namespace accel {
namespace {

Vec3 rotatedToward(const Vec3& from, const Vec3& to, double degrees) {
    const double a = degrees * M_PI / 180;
    return from.normalized() * std::cos(a) + to.normalized() * std::sin(a);
}

TEST(PoseDesign, PoseDesignsHaveTheFacesAndTiltsAsked) {
    for (unsigned count : {9u, 12u, 18u}) {
        const auto design = poseDesign(count);
        ASSERT_EQ(design.size(), count);
        std::set<std::string> labels;
        size_t tilts = 0;
        std::vector<Vec3> directions;
        for (const PoseSpec& pose : design) {
            EXPECT_NEAR(pose.direction.norm(), 1, 1e-12);
            EXPECT_FALSE(pose.instruction.empty());
            labels.insert(pose.label);
            tilts += pose.tilt;
            directions.push_back(pose.direction);
        }
        EXPECT_EQ(labels.size(), count) << "labels are unique";
        EXPECT_EQ(tilts, count - 6);
        EXPECT_LT(designConditioning(directions), 10) << count;
    }
    EXPECT_TRUE(poseDesign(10).empty());
    EXPECT_FALSE(isSupportedPoseCount(6));
}

TEST(PoseDesign, NinePoseDesignTiltsInThreePlanes) {
    const auto design = poseDesign(9);
    std::set<int> normals;
    for (const PoseSpec& pose : design) {
        if (!pose.tilt)
            continue;
        for (int axis = 0; axis < 3; ++axis)
            if (pose.direction[axis] == 0)
                normals.insert(axis);
    }
    EXPECT_EQ(normals.size(), 3u);
    EXPECT_EQ(design[0].label, "+Z up");
    EXPECT_EQ(design[0].direction, Vec3(0, 0, 1));
    EXPECT_NE(design[0].instruction.find("component side up"), std::string::npos);
    EXPECT_EQ(design[6].label, "+X+Y tilt");
    EXPECT_NE(design[6].instruction.find("45"), std::string::npos);
}

TEST(PoseDesign, MatchPoseFindsFacesWithinTolerance) {
    const auto design = poseDesign(9);
    EXPECT_EQ(matchPose(design, Vec3(0, 0, 9.8), 25), 0u);
    EXPECT_EQ(matchPose(design, Vec3(0, 0, -16384), 25), 1u); // any units
    EXPECT_EQ(matchPose(design, rotatedToward(Vec3(1, 0, 0), Vec3(0, 0, 1), 15), 25), 2u);
    EXPECT_FALSE(matchPose(design, Vec3::Zero(), 25));
}

TEST(PoseDesign, MatchPoseAcceptsHandHeldTiltsAnywhereInTheirPlane) {
    const auto design = poseDesign(9);
    const size_t xy = 6;
    for (double tilt : {25.0, 40.0, 45.0, 60.0, 65.0})
        EXPECT_EQ(matchPose(design, rotatedToward(Vec3(1, 0, 0), Vec3(0, 1, 0), tilt), 25), xy)
            << tilt;
    // 10 degrees is a face, not a tilt.
    EXPECT_EQ(matchPose(design, rotatedToward(Vec3(1, 0, 0), Vec3(0, 1, 0), 10), 25), 2u);
    // Out of the plane by more than the tolerance: not this tilt.
    const Vec3 outOfPlane = rotatedToward(Vec3(1, 1, 0), Vec3(0, 0, 1), 30);
    EXPECT_FALSE(poseMatchAngle(design[xy], outOfPlane, 25));
    // The wrong quadrant (+X-Y) is not the +X+Y tilt.
    EXPECT_FALSE(poseMatchAngle(design[xy], Vec3(1, -1, 0), 25));
    EXPECT_NEAR(*poseMatchAngle(design[xy], Vec3(1, 1, 0), 25), 0, 1e-9);
}

TEST(PoseDesign, EighteenPoseDesignMatchesEveryEdge) {
    const auto design = poseDesign(18);
    for (size_t i = 0; i < design.size(); ++i)
        EXPECT_EQ(matchPose(design, design[i].direction * 9.8, kPoseToleranceDeg), i)
            << design[i].label;
}

TEST(PoseDesign, AngleBetweenIsAccurateAtSmallAngles) {
    EXPECT_NEAR(angleBetweenDeg(Vec3(1, 0, 0), Vec3(1, 1e-6, 0)), 1e-6 * 180 / M_PI, 1e-15);
    EXPECT_NEAR(angleBetweenDeg(Vec3(1, 0, 0), Vec3(-1, 0, 0)), 180, 1e-12);
}

} // namespace
} // namespace accel
