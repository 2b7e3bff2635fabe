// SPDX-License-Identifier: LGPL-2.1-or-later
// The gyro's bias from the still poses (session/gyro_bias.h): the mean of
// the poses' means and its standard error, and when there is none.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "session/gyro_bias.h"
#include "wizard/gyro_pose.h"

namespace accel {
namespace {

constexpr double kScale = 0.001064724;

TEST(GyroBias, MeanAndStandardErrorOverThePoses) {
    // Nine poses at (25, -38, 13) counts, one axis spread by +-1 count.
    std::vector<Vec3> means;
    for (int i = 0; i < 9; ++i)
        means.emplace_back(25 + (i % 2 ? 1.0 : -1.0) * (i < 8), -38, 13);
    std::optional<GyroCalibration> g = estimateGyroBias(means, kScale);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->poses, 9u);
    EXPECT_NEAR(g->bias.x(), 25 * kScale, 1e-15);
    EXPECT_NEAR(g->bias.y(), -38 * kScale, 1e-15);
    EXPECT_NEAR(g->bias.z(), 13 * kScale, 1e-15);
    // Sample sd over 9 values, 8 of them +-1 around the mean: sqrt(8 / 8) = 1.
    EXPECT_NEAR(g->biasStderr.x(), kScale / 3, 1e-12);
    // Zero but for rounding (aarch64 fuses multiply-adds).
    EXPECT_NEAR(g->biasStderr.y(), 0, 1e-15);
    const nlohmann::json j = gyroBiasToJson(*g);
    EXPECT_EQ(j["poses"], 9);
    EXPECT_EQ(j["units"], "rad/s");
    EXPECT_DOUBLE_EQ(j["bias"][1].get<double>(), g->bias.y());
    EXPECT_DOUBLE_EQ(j["bias_stderr"][0].get<double>(), g->biasStderr.x());
}

TEST(GyroBias, NoneWithoutTwoPosesAScaleOrAPlausibleValue) {
    const std::vector<Vec3> one{Vec3(1, 2, 3)};
    EXPECT_FALSE(estimateGyroBias(one, kScale));
    const std::vector<Vec3> two{Vec3(1, 2, 3), Vec3(1, 2, 3)};
    EXPECT_TRUE(estimateGyroBias(two, kScale));
    EXPECT_FALSE(estimateGyroBias(two, 0));
    EXPECT_FALSE(estimateGyroBias(two, std::nan("")));
    // 2000 counts at +-2000 deg/s is 122 deg/s at rest: a broken gyro.
    const std::vector<Vec3> wild{Vec3(2000, 0, 0), Vec3(2000, 0, 0)};
    EXPECT_FALSE(estimateGyroBias(wild, kScale));
}

TEST(GyroPose, MeanOnlyWhenEverySampleHasTheGyro) {
    std::vector<Sample> samples(4);
    for (size_t i = 0; i < samples.size(); ++i)
        samples[i].gyroCounts = std::array<int16_t, 3>{int16_t(10 + i), -5, 0};
    std::optional<Vec3> m = meanGyroCounts(samples);
    ASSERT_TRUE(m);
    EXPECT_EQ(*m, Vec3(11.5, -5, 0));
    samples[2].gyroCounts.reset();
    EXPECT_FALSE(meanGyroCounts(samples));
    EXPECT_FALSE(meanGyroCounts({}));
}

} // namespace
} // namespace accel
