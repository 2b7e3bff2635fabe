// SPDX-License-Identifier: LGPL-2.1-or-later
// Tests of the shared simulated sensor: the other areas' tests rely on it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <gtest/gtest.h>

#include "base/units.h"
#include "support/held_out.h"
#include "support/pose_designs.h"
#include "support/simulated_mpu6050.h"

namespace accel::test {
namespace {

TEST(Fit, SimulatedSensorTruthMapsReadingsBackToGravity) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 7});
    const CalibrationModel truth = sensor.truth();
    for (const Vec3& d : randomOrientations(20, 3)) {
        const Vec3 reading = sensor.expectedReading(d * kStandardGravity);
        EXPECT_NEAR(truth.correct(reading).norm(), kStandardGravity, 1e-12);
    }
    EXPECT_NEAR(heldOutError(truth, sensor, randomOrientations(50, 4)).maxMg, 0, 1e-9);
}

TEST(Fit, SimulatedSensorStaysWithinTheDatasheet) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        SimulatedMpu6050 sensor(SensorOptions{.seed = seed});
        const Mat3& k = sensor.sensitivity();
        for (int i = 0; i < 3; ++i) {
            EXPECT_LE(std::abs(k(i, i) - 1), 0.03);
            EXPECT_LE(std::abs(sensor.offset()[i]), 0.050 * kStandardGravity);
            for (int j = 0; j < 3; ++j) {
                if (i != j) {
                    EXPECT_LE(std::abs(k(i, j)), 0.02);
                }
            }
        }
    }
}

TEST(Fit, SimulatedSensorIsReproducibleFromItsSeed) {
    SimulatedMpu6050 a(SensorOptions::realistic(5));
    SimulatedMpu6050 b(SensorOptions::realistic(5));
    const auto sa = a.pose(Vec3::UnitZ(), 1);
    const auto sb = b.pose(Vec3::UnitZ(), 1);
    ASSERT_EQ(sa.size(), 50u);
    for (size_t k = 0; k < sa.size(); ++k)
        EXPECT_EQ(sa[k].counts, sb[k].counts);
    SimulatedMpu6050 c(SensorOptions::realistic(6));
    EXPECT_NE(c.offset(), a.offset());
}

TEST(Fit, SimulatedSensorQuantisesAtTheDriverScaleWithTheDatasheetNoise) {
    SensorOptions options;
    options.seed = 11;
    SimulatedMpu6050 sensor(options);
    const auto samples = sensor.samples(Vec3(0, 0, kStandardGravity), 20000);
    // 1 g reads 9.80665 / 0.000598 = 16399 counts (not 16384) times the sensitivity.
    const Vec3 mean = meanReading(samples, options.scale);
    const Vec3 expected = sensor.expectedReading(Vec3(0, 0, kStandardGravity));
    EXPECT_LT((mean - expected).cwiseAbs().maxCoeff(), 5 * options.scale);

    // Per-sample noise: 400 ug/sqrt(Hz) x sqrt(21 Hz) = 1.83 mg = 3.0 counts.
    double sum = 0;
    for (const Sample& s : samples) {
        const double d = s.counts[0] - expected.x() / options.scale;
        sum += d * d;
    }
    const double rmsCounts = std::sqrt(sum / static_cast<double>(samples.size()));
    EXPECT_NEAR(rmsCounts, 400e-6 * kStandardGravity * std::sqrt(21.0) / options.scale, 0.15);

    // 50 Hz timestamps.
    EXPECT_EQ(samples[1].timestampNs - samples[0].timestampNs, 20'000'000);
}

TEST(Fit, SimulatedSensorSaturatesAtTheInt16Rails) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 2});
    const auto samples = sensor.samples(Vec3(0, 40, -40), 10); // ~4 g: beyond +-2 g
    for (const Sample& s : samples) {
        EXPECT_EQ(s.counts[1], INT16_MAX);
        EXPECT_EQ(s.counts[2], INT16_MIN);
    }
}

TEST(Fit, SimulatedSensorNonlinearityBendsTheResponseByHalfAPercentOfFullScale) {
    SensorOptions options;
    options.seed = 3;
    options.nonlinearityFs = 0.005;
    SimulatedMpu6050 nonlinear(options);
    options.nonlinearityFs = 0;
    SimulatedMpu6050 linear(options);
    const double fullScale = 2 * kStandardGravity;
    const Vec3 f(fullScale, 0, 0);
    const double bend = nonlinear.expectedReading(f).x() - linear.expectedReading(f).x();
    // Quadratic term on the sensed value (K f)_x, within the sensitivity spread.
    EXPECT_NEAR(std::abs(bend), 0.005 * fullScale, 0.005 * fullScale * 0.07);
}

// The mean reading of a new pose, the board flat (+Z up), in m/s^2.
Vec3 flatReading(SimulatedMpu6050& sensor) {
    return meanReading(sensor.pose(Vec3::UnitZ(), 0.2), sensor.options().scale);
}

TEST(Fit, SimulatedSensorPlacesPosesOneDegreeOffWhenAsked) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 4, .noiseDensityUg = 0, .placementErrorDeg = 1});
    const CalibrationModel truth = sensor.truth();
    const Vec3 placed = flatReading(sensor);
    const Vec3 intended = sensor.expectedReading(Vec3::UnitZ() * sensor.options().gravity);
    // truth.correct() returns R f for one fixed rotation R, so the angle
    // between the corrected readings is the angle between the true forces.
    const double cosine =
        truth.correct(placed).normalized().dot(truth.correct(intended).normalized());
    const double angle = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / std::numbers::pi;
    EXPECT_NEAR(angle, 1.0, 0.02); // quantisation: 0.000598 / 9.8 rad = 0.0035 degrees
}

TEST(Fit, SimulatedSensorJumpsItsOffsetBetweenPoses) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 8, .noiseDensityUg = 0, .offsetJumpMg = 1});
    const Vec3 first = flatReading(sensor);
    const Vec3 second = flatReading(sensor);
    const double jumpMg = (first - second).norm() / kMg;
    EXPECT_GT(jumpMg, 0.1);
    EXPECT_LT(jumpMg, 2.2); // two jumps of 1 mg, plus quantisation
}

TEST(Fit, SimulatedSensorMovesBetweenPosesAndComesToRest) {
    SensorOptions options;
    options.seed = 9;
    SimulatedMpu6050 sensor(options);
    const auto moving = sensor.transition(Vec3::UnitZ(), Vec3::UnitX(), 2.0, 3.0);
    ASSERT_EQ(moving.size(), 100u);
    const auto reading = [&](const Sample& s) -> Vec3 {
        return Vec3(s.counts[0], s.counts[1], s.counts[2]) * options.scale;
    };
    // Starts at the first pose, ends at the second, shakes in between.
    EXPECT_GT(reading(moving.front()).z(), 9.0);
    EXPECT_GT(reading(moving.back()).x(), 9.0);
    double spread = 0;
    for (const Sample& s : moving)
        spread = std::max(spread, std::abs(reading(s).norm() - kStandardGravity));
    EXPECT_GT(spread, 1.0);
    // Timestamps continue with the next pose.
    const auto still = sensor.pose(Vec3::UnitX(), 0.1);
    EXPECT_EQ(still.front().timestampNs - moving.back().timestampNs, 20'000'000);
}

TEST(Fit, NominalDesignsHaveTheAgreedSizesAndUnitDirections) {
    for (const unsigned n : {9u, 12u, 18u}) {
        const auto design = nominalDesign(n);
        ASSERT_EQ(design.size(), n);
        for (const Vec3& d : design)
            EXPECT_NEAR(d.norm(), 1, 1e-12);
    }
    EXPECT_TRUE(nominalDesign(7).empty());
}

TEST(Fit, SimulatedSensorStaysAtTheReferenceTemperatureByDefault) {
    SimulatedMpu6050 sensor(SensorOptions{.seed = 9});
    const auto samples = sensor.samples(Vec3(0, 0, kStandardGravity), 100);
    for (const Sample& s : samples)
        EXPECT_NEAR(s.temperatureC, 25.0, 0.0015); // TEMP_OUT's resolution: 1/340 degC
    EXPECT_EQ(sensor.offsetAt(sensor.temperature()), sensor.offset());
}

TEST(Fit, SimulatedSensorWarmsUpExponentiallyAndItsOffsetFollows) {
    SensorOptions options;
    options.seed = 10;
    options.noiseDensityUg = 0;
    options.thermal = ThermalOptions::warmup(15, 60);
    SimulatedMpu6050 sensor(options);
    EXPECT_DOUBLE_EQ(sensor.temperatureAt(0), 25);
    EXPECT_NEAR(sensor.temperatureAt(60), 25 + 15 * (1 - std::exp(-1.0)), 1e-12);
    EXPECT_NEAR(sensor.temperatureAt(1e5), 40, 1e-9);

    // The register's temperature in each sample, on the sample clock.
    const auto samples = sensor.samples(Vec3(0, 0, kStandardGravity), 50 * 600); // ten minutes
    EXPECT_NEAR(samples.front().temperatureC, 25, 0.0015);
    EXPECT_NEAR(samples[50 * 60].temperatureC, sensor.temperatureAt(60), 0.0015);
    EXPECT_NEAR(samples.back().temperatureC, 40, 0.01);

    // 15 degC at 0.5, 0.5, 0.9 mg/degC: 7.5, 7.5, 13.5 mg (and z's 1 g grows 0.3 %).
    const Vec3 drift = (sensor.offsetAt(40) - sensor.offset()) / kMg;
    EXPECT_NEAR(drift.x(), 7.5, 1e-9);
    EXPECT_NEAR(drift.y(), 7.5, 1e-9);
    EXPECT_NEAR(drift.z(), 13.5, 1e-9);
    // Each sample is the noise-free reading at its own (register's) temperature,
    // to the half count of quantisation (1/680 degC of register rounding is
    // 0.6 ug at 0.9 mg/degC).
    for (size_t k : {size_t(0), size_t(50 * 60), samples.size() - 1}) {
        const Vec3 want = sensor.expectedReading(Vec3(0, 0, kStandardGravity), Vec3::Zero(),
                                                 samples[k].temperatureC);
        for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(samples[k].counts[i] * options.scale, want[i], 0.51 * options.scale) << k;
    }
    // And the warm part reads 7.5, 7.5, 13.5 mg higher, plus 0.3 % of z's 1 g.
    const Vec3 shift = sensor.expectedReading(Vec3(0, 0, kStandardGravity), Vec3::Zero(), 40) -
                       sensor.expectedReading(Vec3(0, 0, kStandardGravity));
    EXPECT_NEAR(shift.z() / kMg, 13.5 + 15 * 2e-4 * sensor.sensitivity()(2, 2) * 1000, 0.01);
}

TEST(Fit, SimulatedSensorFollowsItsAmbientCurveAndTheQuadraticDrift) {
    SensorOptions options;
    options.seed = 12;
    options.thermal.ambientCurve = {{10, 20}, {20, 40}, {30, 40}};
    options.thermal.offsetDriftMgPerC2 = Vec3(0.01, 0, -0.02);
    SimulatedMpu6050 sensor(options);
    EXPECT_DOUBLE_EQ(sensor.temperatureAt(0), 20); // held before the first point
    EXPECT_DOUBLE_EQ(sensor.temperatureAt(15), 30);
    EXPECT_DOUBLE_EQ(sensor.temperatureAt(100), 40); // and after the last
    const Vec3 drift = (sensor.offsetAt(45) - sensor.offset()) / kMg;
    EXPECT_NEAR(drift.x(), 0.01 * 400, 1e-9);
    EXPECT_NEAR(drift.z(), -0.02 * 400, 1e-9);
    sensor.samples(Vec3::UnitZ(), 50 * 15);
    EXPECT_NEAR(sensor.temperature(), 30, 1e-9);
}

} // namespace
} // namespace accel::test
