// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "base/units.h"
#include "fit/ellipsoid_start.h"
#include "fit/fit.h"
#include "fit/levenberg_marquardt.h"
#include "support/held_out.h"
#include "support/pose_designs.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

using test::nominalDesign;

constexpr double kLocalG = 9.7915; // deliberately not 9.80665

// A sensor at the edge of the datasheet: 3 % scale, 2 % cross-axis, 50 mg offset.
CalibrationModel edgeOfDatasheet() {
    CalibrationModel truth;
    truth.S << 1.03, 0.02, -0.015, //
        0.02, 0.97, 0.01,          //
        -0.015, 0.01, 1.025;
    truth.O = Vec3(0.49, -0.3, 0.2);
    return truth;
}

// Exact readings V = S^-1 f + O of a sensor whose calibration is truth.
std::vector<Vec3> exactReadings(const CalibrationModel& truth, const std::vector<Vec3>& directions,
                                double g) {
    std::vector<Vec3> readings;
    const Mat3 inverse = truth.S.inverse();
    for (const Vec3& d : directions)
        readings.push_back(inverse * (d.normalized() * g) + truth.O);
    return readings;
}

// The same, divided by g: the fit's internal, normalised readings.
std::vector<Vec3> normalisedReadings(const CalibrationModel& truth,
                                     const std::vector<Vec3>& directions) {
    std::vector<Vec3> u;
    for (const Vec3& v : exactReadings(truth, directions, kLocalG))
        u.push_back(v / kLocalG);
    return u;
}

FitOptions localOptions() {
    FitOptions options;
    options.gravity = kLocalG;
    return options;
}

TEST(Fit, RecoversTheModelExactlyWhenDataIsNoiseFree) {
    const CalibrationModel truth = edgeOfDatasheet();
    for (const unsigned count : {9u, 12u, 18u}) {
        const auto readings = exactReadings(truth, nominalDesign(count), kLocalG);
        const auto result = fitCalibration(readings, localOptions());
        ASSERT_TRUE(result) << result.error().message;
        EXPECT_TRUE(result->converged);
        EXPECT_LT((result->model.S - truth.S).cwiseAbs().maxCoeff(), 1e-12) << count << " poses";
        EXPECT_LT((result->model.O - truth.O).cwiseAbs().maxCoeff(), 1e-11) << count << " poses";
        EXPECT_LT(result->residualRms, 1e-12);
        EXPECT_EQ(result->residuals.size(), count);
        EXPECT_GT(result->conditioning, 1);
        EXPECT_LT(result->conditioning, 10);
    }
}

TEST(Fit, ConvergesFromTheNominalStartInAFewGaussNewtonSteps) {
    const CalibrationModel truth = edgeOfDatasheet();
    const std::vector<Vec3> u = normalisedReadings(truth, nominalDesign(9));

    const fit::RefineResult fromNominal = fit::refine(u, CalibrationModel{}, {50, 1.6e-6});
    ASSERT_TRUE(fromNominal.converged);
    std::printf("[ figures  ] iterations from the nominal start: %d\n", fromNominal.iterations);
    EXPECT_LE(fromNominal.iterations, 6);
    EXPECT_LT((fromNominal.model.S - truth.S).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((fromNominal.model.O * kLocalG - truth.O).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Fit, ConvergesInOneStepFromTheEllipsoidStartWhenNinePosesAreExact) {
    const CalibrationModel truth = edgeOfDatasheet();
    const std::vector<Vec3> u = normalisedReadings(truth, nominalDesign(9));

    // Nine points determine the quadric: the closed form is the solution.
    const auto start = fit::ellipsoidStart(u);
    ASSERT_TRUE(start);
    EXPECT_LT((start->S - truth.S).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((start->O * kLocalG - truth.O).cwiseAbs().maxCoeff(), 1e-8);

    const fit::RefineResult refined = fit::refine(u, *start, {50, 1.6e-6});
    ASSERT_TRUE(refined.converged);
    std::printf("[ figures  ] iterations from the ellipsoid start: %d\n", refined.iterations);
    EXPECT_LE(refined.iterations, 2);
}

TEST(Fit, ConvergesFromBothStartsOnNoisyMeansOfARealisticSensor) {
    int worstNominal = 0, worstEllipsoid = 0;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        test::SimulatedMpu6050 sensor(test::SensorOptions::realistic(seed));
        std::vector<Vec3> u;
        for (const Vec3& v : test::capturePoseMeans(sensor, nominalDesign(9), 20))
            u.push_back(v / sensor.options().gravity);
        const fit::RefineResult fromNominal = fit::refine(u, CalibrationModel{}, {50, 1.6e-6});
        const auto start = fit::ellipsoidStart(u);
        ASSERT_TRUE(start);
        const fit::RefineResult fromEllipsoid = fit::refine(u, *start, {50, 1.6e-6});
        ASSERT_TRUE(fromNominal.converged && fromEllipsoid.converged);
        // Both reach the same minimum.
        EXPECT_LT((fromNominal.model.S - fromEllipsoid.model.S).cwiseAbs().maxCoeff(), 1e-9);
        worstNominal = std::max(worstNominal, fromNominal.iterations);
        worstEllipsoid = std::max(worstEllipsoid, fromEllipsoid.iterations);
    }
    std::printf("[ figures  ] realistic sensor, nine poses: at most %d iterations from the "
                "nominal start, %d from the ellipsoid start\n",
                worstNominal, worstEllipsoid);
    EXPECT_LE(worstNominal, 6);
    EXPECT_LE(worstEllipsoid, 2);
}

TEST(Fit, EllipsoidStartFallsBackWhenPointsAreCoplanar) {
    // A circle in the x-y plane lies on infinitely many quadrics.
    std::vector<Vec3> u;
    for (int k = 0; k < 12; ++k)
        u.emplace_back(std::cos(k * 0.5), std::sin(k * 0.5), 0);
    EXPECT_FALSE(fit::ellipsoidStart(u));
}

// refine() from a hard start (up to 100 iterations), how it got there
// printed as the figures of `what`.
fit::RefineResult refineWithFigures(const std::vector<Vec3>& u, const CalibrationModel& start,
                                    const char* what) {
    const fit::RefineResult refined = fit::refine(u, start, {100, 1.6e-6});
    std::printf("[ figures  ] %s: %d iterations, %d shortened, %d damped steps\n", what,
                refined.iterations, refined.shortenedSteps, refined.dampedSteps);
    return refined;
}

TEST(Fit, LineSearchBringsAFarStartHome) {
    // Far from the solution the Gauss-Newton model overshoots; the line
    // search must shorten those steps and still reach the minimum.
    const CalibrationModel truth = edgeOfDatasheet();
    const std::vector<Vec3> u = normalisedReadings(truth, nominalDesign(12));
    CalibrationModel far;
    far.S = 0.3 * Mat3::Identity(); // 70 % scale error
    far.O = Vec3(0.6, -0.5, 0.4);   // offsets of half a g
    const fit::RefineResult refined = refineWithFigures(u, far, "far start");
    ASSERT_TRUE(refined.converged);
    EXPECT_GT(refined.shortenedSteps, 0);
    EXPECT_LT((refined.model.S.cwiseAbs() - truth.S.cwiseAbs()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((refined.model.O * kLocalG - truth.O).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Fit, DampingTakesOverWhenTheLineSearchFails) {
    // A start with large cross terms on ten random poses: along some
    // Gauss-Newton directions no step of 1/16 or more lowers the cost, and
    // Levenberg-Marquardt damping has to turn the step towards the gradient.
    // The start is far enough out that the outcome depends on the poses: on
    // most other seeds the descent runs off towards a degenerate ellipsoid
    // (one eigenvalue of S -> 0) and stops at the cap.  That is why the pose
    // set must be the same on every architecture (see the next test).
    const CalibrationModel truth = edgeOfDatasheet();
    const std::vector<Vec3> u = normalisedReadings(truth, test::randomOrientations(10, 61));
    CalibrationModel start;
    start.S << 0.477, 0.279, 0.061, //
        0.279, 0.477, -0.170,       //
        0.061, -0.170, 0.477;
    start.O = Vec3(0.654, -0.499, 0.624);
    const fit::RefineResult refined = refineWithFigures(u, start, "hard start");
    ASSERT_TRUE(refined.converged);
    EXPECT_GT(refined.dampedSteps, 0);
    EXPECT_LT((refined.model.S.cwiseAbs() - truth.S.cwiseAbs()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Fit, RandomPoseSetsAreTheSameOnEveryArchitecture) {
    // randomOrientations() once drew Vec3(normal(rng), normal(rng),
    // normal(rng)): the argument order is unspecified, GCC evaluates right
    // to left on x86-64 and left to right on ARM, so the test above fitted
    // other poses on ARM and ran off (100 iterations, not converged).  These
    // are the x86-64 draws; the tolerance allows libm's last bits.
    const std::vector<Vec3> d = test::randomOrientations(2, 61);
    EXPECT_NEAR(d[0].x(), 0.73431413614079744, 1e-12);
    EXPECT_NEAR(d[0].y(), 0.43497417026752899, 1e-12);
    EXPECT_NEAR(d[0].z(), -0.52113359195495079, 1e-12);
    EXPECT_NEAR(d[1].x(), -0.51311661052984125, 1e-12);
    EXPECT_NEAR(d[1].y(), -0.83469780174325803, 1e-12);
    EXPECT_NEAR(d[1].z(), -0.19997730812104605, 1e-12);
}

TEST(Fit, StopRuleConvergesWhenParametersAreExactlyZero) {
    /*
     * An ideal sensor: O = 0 and no cross terms.  The paper's Eq. 9 divides
     * each step by the mean of the parameter's last two values, which is 0
     * (or rounding noise) for six of the nine here, so it never fires.
     */
    const CalibrationModel ideal;
    const std::vector<Vec3> u = normalisedReadings(ideal, nominalDesign(9));

    CalibrationModel start;
    start.S = Vec3(1.02, 0.98, 1.01).asDiagonal();
    start.O = Vec3(0.01, -0.01, 0.005);
    const fit::RefineResult refined = fit::refine(u, start, {50, 1.6e-6});
    EXPECT_TRUE(refined.converged);
    EXPECT_LE(refined.iterations, 6);
    EXPECT_LT(refined.model.O.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((refined.model.S - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Fit, ReportsNotConvergedWhenTheIterationCapIsReached) {
    const std::vector<Vec3> u = normalisedReadings(edgeOfDatasheet(), nominalDesign(9));
    const fit::RefineResult capped = fit::refine(u, CalibrationModel{}, {1, 1.6e-6});
    EXPECT_FALSE(capped.converged);
    EXPECT_EQ(capped.iterations, 1);
}

TEST(Fit, ReturnsPositiveDefiniteSWhenTheIterationLandsOnMinusS) {
    // -S fits exactly as well (pitfall 3): the iteration started at -I stays there.
    const CalibrationModel truth = edgeOfDatasheet();
    const std::vector<Vec3> u = normalisedReadings(truth, nominalDesign(12));
    CalibrationModel mirrored;
    mirrored.S = -Mat3::Identity();
    const fit::RefineResult refined = fit::refine(u, mirrored, {50, 1.6e-6});
    ASSERT_TRUE(refined.converged);
    EXPECT_LT((refined.model.S + truth.S).cwiseAbs().maxCoeff(), 1e-10); // it found -S

    // The public fit never returns it, whatever the iteration does.
    const auto result =
        fitCalibration(exactReadings(truth, nominalDesign(12), kLocalG), localOptions());
    ASSERT_TRUE(result);
    EXPECT_TRUE(isSymmetricPositiveDefinite(result->model.S));
    EXPECT_LT((result->model.S - truth.S).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Fit, RejectsFewerThanNinePoses) {
    auto readings = exactReadings(edgeOfDatasheet(), nominalDesign(9), kLocalG);
    readings.pop_back();
    const auto result = fitCalibration(readings, localOptions());
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, -EINVAL);
    EXPECT_NE(result.error().message.find("nine"), std::string::npos) << result.error().message;
}

TEST(Fit, RejectsTiltsThatAllLieInOnePlane) {
    std::vector<Vec3> directions = test::sixFaces();
    directions.emplace_back(0.8, 0.6, 0);
    directions.emplace_back(-0.6, 0.8, 0);
    directions.emplace_back(0.6, -0.8, 0);
    const auto result =
        fitCalibration(exactReadings(edgeOfDatasheet(), directions, kLocalG), localOptions());
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, -EINVAL);
    EXPECT_NE(result.error().message.find("conditioning"), std::string::npos);
}

TEST(Fit, RejectsADesignWithoutTilts) {
    std::vector<Vec3> directions = test::sixFaces();
    for (const Vec3& face : test::sixFaces()) {
        if (directions.size() < 9)
            directions.push_back(face); // repeats of faces add no information
    }
    const auto result =
        fitCalibration(exactReadings(edgeOfDatasheet(), directions, kLocalG), localOptions());
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, -EINVAL);
}

TEST(Fit, HonoursTheConditioningLimitOption) {
    FitOptions options = localOptions();
    options.maxConditioning = 2; // the paper's design measures about 3.6
    const auto result =
        fitCalibration(exactReadings(edgeOfDatasheet(), nominalDesign(9), kLocalG), options);
    ASSERT_FALSE(result);
    EXPECT_NE(result.error().message.find("conditioning"), std::string::npos);
}

TEST(Fit, FitsWhenACrossTermIsOnlyWeaklyObserved) {
    /*
     * The real MPU6050 recording's geometry: faces placed by hand (a few
     * degrees off) and tilts in the y-z and x-z planes only, so Sxy is seen
     * only through the placement errors.  Weak, but not degenerate: the fit
     * must go through and say so through its conditioning.
     */
    std::vector<Vec3> directions = test::sixFaces();
    directions.push_back(Vec3(0, 0.7, 0.7).normalized());
    directions.push_back(Vec3(0, -0.65, 0.75).normalized());
    directions.push_back(Vec3(-0.9, 0, 0.37).normalized());
    directions.push_back(Vec3(0.56, 0, 0.83).normalized());
    test::SensorOptions sensorOptions = test::SensorOptions::realistic(3);
    sensorOptions.placementErrorDeg = 3;
    test::SimulatedMpu6050 sensor(sensorOptions);
    const auto means = test::capturePoseMeans(sensor, directions, 20);

    FitOptions options;
    options.gravity = sensorOptions.gravity;
    const auto result = fitCalibration(means, options);
    ASSERT_TRUE(result) << result.error().message;
    EXPECT_TRUE(result->converged);
    EXPECT_GT(result->conditioning, 3 * designConditioning(nominalDesign(9)));
    EXPECT_LT(result->conditioning, kMaxDesignConditioning);
    EXPECT_TRUE(result->leaveOneOutRms);
}

TEST(Fit, RejectsNonFiniteReadingsNamingThePose) {
    auto readings = exactReadings(edgeOfDatasheet(), nominalDesign(9), kLocalG);
    readings[4].y() = std::numeric_limits<double>::quiet_NaN();
    const auto result = fitCalibration(readings, localOptions());
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, -EINVAL);
    EXPECT_NE(result.error().message.find("pose 5"), std::string::npos) << result.error().message;
}

TEST(Fit, RejectsNonPositiveGravity) {
    FitOptions options = localOptions();
    options.gravity = 0;
    EXPECT_FALSE(
        fitCalibration(exactReadings(edgeOfDatasheet(), nominalDesign(9), kLocalG), options));
}

TEST(Fit, OmitsLeaveOneOutWithNinePoses) {
    const auto result =
        fitCalibration(exactReadings(edgeOfDatasheet(), nominalDesign(9), kLocalG), localOptions());
    ASSERT_TRUE(result);
    EXPECT_FALSE(result->leaveOneOutRms);
    EXPECT_FALSE(result->leaveOneOutMax);
}

TEST(Fit, LeaveOneOutFindsTheOnePoseThatDisagrees) {
    // Twelve exact poses but one is 5 mg off: the fit's own residual hides
    // part of it; predicting that pose from the other eleven shows all of it.
    auto readings = exactReadings(edgeOfDatasheet(), nominalDesign(12), kLocalG);
    const double error = 5 * kMilliG;
    readings[7] += readings[7].normalized() * error;
    const auto result = fitCalibration(readings, localOptions());
    ASSERT_TRUE(result) << result.error().message;
    ASSERT_TRUE(result->leaveOneOutRms && result->leaveOneOutMax);
    EXPECT_LT(std::abs(result->residuals[7]), error);
    // The others predict it to within the sensor's scale spread (a few %).
    EXPECT_NEAR(*result->leaveOneOutMax, error, 0.1 * error);
    EXPECT_GT(*result->leaveOneOutRms, result->residualRms);
}

TEST(Fit, LeaveOneOutIsZeroWhenAllPosesAgree) {
    const auto result = fitCalibration(exactReadings(edgeOfDatasheet(), nominalDesign(18), kLocalG),
                                       localOptions());
    ASSERT_TRUE(result);
    ASSERT_TRUE(result->leaveOneOutMax);
    EXPECT_LT(*result->leaveOneOutMax, 1e-10);
}

TEST(Fit, SkipsLeaveOneOutWhenAskedTo) {
    FitOptions options = localOptions();
    options.leaveOneOut = false;
    const auto result =
        fitCalibration(exactReadings(edgeOfDatasheet(), nominalDesign(18), kLocalG), options);
    ASSERT_TRUE(result);
    EXPECT_FALSE(result->leaveOneOutRms);
}

TEST(Fit, SkipsLeaveOneOutOnRawSampleCounts) {
    const auto readings = exactReadings(
        edgeOfDatasheet(), test::randomOrientations(kMaxLeaveOneOutPoses + 1, 5), kLocalG);
    const auto result = fitCalibration(readings, localOptions());
    ASSERT_TRUE(result);
    EXPECT_FALSE(result->leaveOneOutRms);
    EXPECT_LT((result->model.S - edgeOfDatasheet().S).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Fit, IgnoresPoseOrder) {
    // Labels and order carry no information the fit may use.
    auto readings = exactReadings(edgeOfDatasheet(), nominalDesign(12), kLocalG);
    readings[3] += Vec3(0.003, -0.002, 0.001);
    const auto forward = fitCalibration(readings, localOptions());
    std::reverse(readings.begin(), readings.end());
    const auto backward = fitCalibration(readings, localOptions());
    ASSERT_TRUE(forward && backward);
    EXPECT_LT((forward->model.S - backward->model.S).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((forward->model.O - backward->model.O).cwiseAbs().maxCoeff(), 1e-10);
}

} // namespace
} // namespace accel
