// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "fit/six_position.h"
#include "support/pose_designs.h"

namespace accel {
namespace {

constexpr double kG = 9.7915;

// Readings of a per-axis sensor: V_i = f_i / scale_i + bias_i.
std::vector<Vec3> perAxisReadings(const Vec3& scale, const Vec3& bias,
                                  const std::vector<Vec3>& directions) {
    std::vector<Vec3> readings;
    for (const Vec3& d : directions)
        readings.push_back((d.normalized() * kG).cwiseQuotient(scale) + bias);
    return readings;
}

TEST(Fit, SixPositionRecoversPerAxisBiasAndScale) {
    const Vec3 scale(1.02, 0.97, 1.01);
    const Vec3 bias(0.3, -0.2, 0.45);
    // The nine-pose design: the tilts must be ignored, wherever they are.
    const auto readings = perAxisReadings(scale, bias, test::nominalDesign(9));
    const auto result = fitSixPosition(readings, kG);
    ASSERT_TRUE(result);
    EXPECT_TRUE(result->scale.isApprox(scale, 1e-12));
    EXPECT_TRUE(result->bias.isApprox(bias, 1e-12));
    EXPECT_TRUE(result->model.S.isApprox(Mat3(scale.asDiagonal()), 1e-12));
    EXPECT_EQ(result->model.O, result->bias);
    for (const Vec3& v : readings)
        EXPECT_NEAR(result->model.correct(v).norm(), kG, 1e-9);
}

TEST(Fit, SixPositionFindsFacesRegardlessOfOrder) {
    auto readings = perAxisReadings(Vec3(1, 1, 1), Vec3(0.1, 0.2, 0.3), test::nominalDesign(12));
    std::reverse(readings.begin(), readings.end());
    const auto result = fitSixPosition(readings, kG);
    ASSERT_TRUE(result);
    EXPECT_TRUE(result->bias.isApprox(Vec3(0.1, 0.2, 0.3), 1e-12));
}

TEST(Fit, SixPositionReturnsNulloptWhenAFaceIsMissing) {
    auto directions = test::nominalDesign(9);
    directions.erase(directions.begin() + 3); // -y
    EXPECT_FALSE(fitSixPosition(perAxisReadings(Vec3(1, 1, 1), Vec3::Zero(), directions), kG));
}

TEST(Fit, SixPositionReturnsNulloptWhenOnlyTiltsArePresent) {
    // The eighteen-pose design without its faces: all edges, 45 degrees from every axis.
    auto directions = test::nominalDesign(18);
    directions.erase(directions.begin(), directions.begin() + 6);
    EXPECT_FALSE(fitSixPosition(perAxisReadings(Vec3(1, 1, 1), Vec3::Zero(), directions), kG));
}

} // namespace
} // namespace accel
