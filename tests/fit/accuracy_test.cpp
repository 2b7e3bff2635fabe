// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Accuracy of the fit on the simulated MPU6050, measured only at held-out
 * orientations (never at the calibration poses, where a nine-pose fit is
 * exact by construction).  Targets from issue 2; figures are printed so the
 * test log records them.  Each figure is the median over seeded sensors.
 */
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fit/fit.h"
#include "fit/six_position.h"
#include "support/held_out.h"
#include "support/pose_designs.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

using namespace accel::test;

constexpr int kSensors = 25;
constexpr size_t kHeldOut = 200;
constexpr double kSecondsPerPose =
    20; // 1000 samples: noise 0.06 mg, far below the systematic errors

struct Figures {
    std::vector<double> rms, max, looRms, looExpected, sixRms, iterations, conditioning;
};

Figures measure(unsigned poses, SensorOptions (*makeOptions)(uint64_t)) {
    Figures figures;
    for (int seed = 1; seed <= kSensors; ++seed) {
        SensorOptions options = makeOptions(static_cast<uint64_t>(seed));
        options.gravity = 9.7915;
        SimulatedMpu6050 sensor(options);
        const auto means = capturePoseMeans(sensor, nominalDesign(poses), kSecondsPerPose);

        FitOptions fitOptions;
        fitOptions.gravity = options.gravity;
        const auto result = fitCalibration(means, fitOptions);
        EXPECT_TRUE(result) << "seed " << seed << ": " << result.error().message;
        if (!result)
            continue;
        EXPECT_TRUE(result->converged);

        const auto directions = randomOrientations(kHeldOut, 1000 + seed);
        const HeldOutError error = heldOutError(result->model, sensor, directions);
        figures.rms.push_back(error.rmsMg);
        figures.max.push_back(error.maxMg);
        figures.iterations.push_back(result->iterations);
        figures.conditioning.push_back(result->conditioning);
        if (result->leaveOneOutRms && result->leaveOneOutExpectedRms) {
            figures.looRms.push_back(*result->leaveOneOutRms / kMg);
            figures.looExpected.push_back(*result->leaveOneOutExpectedRms / kMg);
        }
        if (const auto six = fitSixPosition(means, options.gravity))
            figures.sixRms.push_back(heldOutError(six->model, sensor, directions).rmsMg);
    }
    const std::string loo = figures.looRms.empty()
                                ? std::string("n/a (nine poses)")
                                : fmt::format("{:.2f} mg at the poses, {:.2f} mg expected",
                                              median(figures.looRms), median(figures.looExpected));
    std::printf("[ figures  ] %2u poses: held-out %.2f mg RMS / %.2f mg max, leave-one-out %s, "
                "six-position %.2f mg RMS, %.0f iterations, conditioning %.2f "
                "(medians of %d sensors)\n",
                poses, median(figures.rms), median(figures.max), loo.c_str(),
                median(figures.sixRms), median(figures.iterations), median(figures.conditioning),
                kSensors);
    return figures;
}

SensorOptions linearSensor(uint64_t seed) {
    SensorOptions options;
    options.seed = seed;
    return options;
}

TEST(Fit, ReachesNoiseLevelOnHeldOutOrientationsWhenTheSensorIsLinear) {
    const Figures nine = measure(9, linearSensor);
    EXPECT_LT(median(nine.rms), 0.2);
    // The per-axis baseline cannot see cross-axis terms: several mg.
    EXPECT_GT(median(nine.sixRms), 3.0);
}

TEST(Fit, StaysWithinTargetOnHeldOutOrientationsWithNinePosesOfARealisticSensor) {
    const Figures nine = measure(9, SensorOptions::realistic);
    EXPECT_LE(median(nine.rms), 2.5); // issue 2
    EXPECT_LT(median(nine.rms), median(nine.sixRms));
    EXPECT_TRUE(nine.looRms.empty()); // nothing to leave out with nine
}

TEST(Fit, StaysWithinTargetOnHeldOutOrientationsWithEighteenPosesOfARealisticSensor) {
    const Figures eighteen = measure(18, SensorOptions::realistic);
    EXPECT_LE(median(eighteen.rms), 1.2); // issue 2
    EXPECT_LT(median(eighteen.rms), median(eighteen.sixRms));
    ASSERT_EQ(eighteen.looExpected.size(), eighteen.rms.size());
    const double atPoses = median(eighteen.looRms) / median(eighteen.rms);
    const double expected = median(eighteen.looExpected) / median(eighteen.rms);
    std::printf("[ figures  ] 18 poses: leave-one-out / held-out = %.2f at the poses, %.2f "
                "expected at new orientations\n",
                atPoses, expected);
    /*
     * Issue 2: the estimate within 30 % of the held-out error.  Measured 1.23
     * referred to new orientations, 1.39 at the poses (fit/leave_one_out.h
     * has why the poses overstate it).  What is left is the quadratic
     * nonlinearity, whose error in |A| is largest at the faces where the
     * refits without a face extrapolate: conservative, as an estimate users
     * act on should be, and never flattering.
     */
    EXPECT_GE(expected, 1.0);
    EXPECT_LE(expected, 1.3);
    EXPECT_GT(atPoses, expected);
}

SensorOptions offsetJumpsOnly(uint64_t seed) {
    SensorOptions options = SensorOptions::realistic(seed);
    options.nonlinearityFs = 0;
    return options;
}

TEST(Fit, LeaveOneOutExpectedErrorIsUnbiasedForRandomPoseErrors) {
    // Independent errors per pose are what the leverage correction assumes
    // (fit/leave_one_out.h): there it must neither flatter nor inflate.
    const Figures eighteen = measure(18, offsetJumpsOnly);
    const double ratio = median(eighteen.looExpected) / median(eighteen.rms);
    std::printf("[ figures  ] 18 poses, offset jumps only: expected / held-out = %.2f, at the "
                "poses %.2f\n",
                ratio, median(eighteen.looRms) / median(eighteen.rms));
    EXPECT_GT(ratio, 0.8);
    EXPECT_LT(ratio, 1.2);
}

TEST(Fit, ImprovesWithTwelvePosesOverNineOnARealisticSensor) {
    const Figures nine = measure(9, SensorOptions::realistic);
    const Figures twelve = measure(12, SensorOptions::realistic);
    EXPECT_LT(median(twelve.rms), median(nine.rms));
    EXPECT_FALSE(twelve.looRms.empty());
}

} // namespace
} // namespace accel
