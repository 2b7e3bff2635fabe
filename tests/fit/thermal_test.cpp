// SPDX-License-Identifier: LGPL-2.1-or-later
// The thermal drift fit on a simulated warm-up, scored at orientations the
// recording never held.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "base/units.h"
#include "fit/thermal.h"
#include "fit/thermal_envelope.h"

namespace accel {
namespace {

constexpr double kAmbientC = 25;

struct Drifting {
    Vec3 linearMgPerC{0.5, 0.5, 0.9}; // the figures, datasheet-sized
    Vec3 quadraticMgPerC2 = Vec3::Zero();
    Vec3 sensitivityPerC = Vec3::Zero(); // fraction per degC (datasheet: up to 2e-4)
    double noiseMg = 3;                  // per sample, 50 Hz (MPU6050 at 44 Hz DLPF)

    Vec3 offset(double c) const {
        const double x = c - kAmbientC;
        return (linearMgPerC * x + quadraticMgPerC2 * x * x) * kMilliG;
    }
    Vec3 read(const Vec3& truth, double c, std::mt19937& rng) const {
        std::normal_distribution<double> noise(0, noiseMg * kMilliG);
        const Vec3 scaled =
            truth.cwiseProduct(Vec3::Ones() + sensitivityPerC * (c - kAmbientC)) + offset(c);
        return scaled + Vec3(noise(rng), noise(rng), noise(rng));
    }
};

// The die warms by `riseC` after power-on with a 5-minute time constant;
// 30 minutes at 50 Hz, the board resting in `orientation`.
std::vector<ThermalSample> warmUp(const Drifting& sensor, const Vec3& orientation, double riseC,
                                  unsigned seed = 1) {
    std::mt19937 rng(seed);
    std::vector<ThermalSample> samples;
    for (int i = 0; i < 30 * 60 * 50; ++i) {
        const double t = i / 50.0;
        const double c = kAmbientC + riseC * (1 - std::exp(-t / 300.0));
        samples.push_back({c, sensor.read(orientation.normalized() * kStandardGravity, c, rng)});
    }
    return samples;
}

// RMS of |a| - g at 26 orientations (faces, edges, corners) other than
// the recording's, at temperature `c`, with and without the drift applied.
struct HeldOut {
    double uncompensatedMg;
    double compensatedMg;
};
HeldOut heldOutError(const Drifting& sensor, const ThermalDrift& drift, double c) {
    double before = 0, after = 0;
    int n = 0;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (x == 0 && y == 0 && z == 0)
                    continue;
                Drifting quiet = sensor;
                quiet.noiseMg = 0;
                std::mt19937 rng(0);
                const Vec3 reading =
                    quiet.read(Vec3(x, y, z).normalized() * kStandardGravity, c, rng);
                before += std::pow(reading.norm() - kStandardGravity, 2);
                after += std::pow((reading - drift.offsetAt(c)).norm() - kStandardGravity, 2);
                ++n;
            }
    return {std::sqrt(before / n) / kMilliG, std::sqrt(after / n) / kMilliG};
}

const Vec3 kResting{0.05, -0.03, 1.0}; // flat on a bench, a little off level

TEST(Thermal, RecoversALinearDriftAndRemovesItAtOtherOrientations) {
    const Drifting sensor;
    const auto samples = warmUp(sensor, kResting, 15);
    const auto fit = fitThermalDrift(samples, kAmbientC);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_GE(fit->spanC, 14);
    EXPECT_EQ(fit->samples, samples.size());
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(fit->drift.degree[a], 1u) << a;
        EXPECT_NEAR(fit->drift.coefficients[a][0] / kMilliG, sensor.linearMgPerC[a], 0.05) << a;
    }
    EXPECT_TRUE(fit->warnings.empty());
    // The held-out folds of the recording itself: the drift is what
    // compensation removes.
    EXPECT_GT(fit->heldOutUncompensated.maxCoeff() / kMilliG, 3);
    EXPECT_LT(fit->heldOutCompensated.maxCoeff() / kMilliG, 0.5);

    const HeldOut warm = heldOutError(sensor, fit->drift, 40);
    std::printf("15 degC warm-up, 0.5/0.5/0.9 mg/degC: |a|-g at 26 held-out orientations "
                "%.2f mg uncompensated, %.2f mg compensated\n",
                warm.uncompensatedMg, warm.compensatedMg);
    EXPECT_GT(warm.uncompensatedMg, 5);
    EXPECT_LE(warm.compensatedMg, 1.0);
    // At the calibration's temperature the drift is zero.
    EXPECT_EQ(fit->drift.offsetAt(kAmbientC), Vec3::Zero());
}

TEST(Thermal, KeepsACurvatureOnlyWhereTheDataShowsIt) {
    Drifting sensor;
    sensor.quadraticMgPerC2 = {0, 0, 0.06};
    const auto fit = fitThermalDrift(warmUp(sensor, kResting, 15, 2), kAmbientC);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_EQ(fit->drift.degree[0], 1u);
    EXPECT_EQ(fit->drift.degree[1], 1u);
    EXPECT_EQ(fit->drift.degree[2], 2u);
    EXPECT_NEAR(fit->drift.coefficients[2][1] / kMilliG, 0.06, 0.01);
    EXPECT_LE(heldOutError(sensor, fit->drift, 40).compensatedMg, 1.0);
}

// The datasheet's worst sensitivity drift cannot be seen from one
// orientation: it stays, and the figure says how much.
TEST(Thermal, SensitivityDriftIsWhatRemains) {
    Drifting sensor;
    sensor.sensitivityPerC = {2e-4, 2e-4, 2e-4};
    const auto fit = fitThermalDrift(warmUp(sensor, kResting, 15, 3), kAmbientC);
    ASSERT_TRUE(fit) << fit.error().message;
    const HeldOut warm = heldOutError(sensor, fit->drift, 40);
    std::printf("with 0.02 %%/degC sensitivity drift as well: %.2f mg uncompensated, %.2f mg "
                "compensated\n",
                warm.uncompensatedMg, warm.compensatedMg);
    EXPECT_LT(warm.compensatedMg, warm.uncompensatedMg);
    // 15 degC x 0.02 %/degC of g is 2.9 mg: the floor of offset-only
    // compensation, at every orientation.
    EXPECT_LT(warm.compensatedMg, 4.0);
}

TEST(Thermal, HoldsTheDriftOutsideTheFittedRange) {
    const auto fit = fitThermalDrift(warmUp(Drifting{}, kResting, 15), kAmbientC);
    ASSERT_TRUE(fit);
    EXPECT_EQ(fit->drift.offsetAt(80), fit->drift.offsetAt(fit->drift.maxC));
    EXPECT_EQ(fit->drift.offsetAt(-20), fit->drift.offsetAt(kAmbientC));
}

TEST(Thermal, RefusesWhatDoesNotDetermineTheDrift) {
    const Drifting sensor;
    auto small = fitThermalDrift(warmUp(sensor, kResting, 6), kAmbientC);
    ASSERT_FALSE(small);
    EXPECT_NE(small.error().message.find("at least 10 degC"), std::string::npos)
        << small.error().message;

    EXPECT_FALSE(fitThermalDrift({}, kAmbientC));
    EXPECT_FALSE(fitThermalDrift(warmUp(sensor, kResting, 15), std::nan("")));

    // The board turned half-way through.
    auto moved = warmUp(sensor, kResting, 15);
    for (size_t i = moved.size() / 2; i < moved.size(); ++i)
        moved[i].acceleration =
            Vec3(moved[i].acceleration.z(), moved[i].acceleration.x(), moved[i].acceleration.y());
    const auto fit = fitThermalDrift(moved, kAmbientC);
    ASSERT_FALSE(fit);
    EXPECT_NE(fit.error().message.find("not still"), std::string::npos) << fit.error().message;
}

TEST(Thermal, DropsSamplesThatAreNotNumbersAndBoundsItsMemory) {
    auto samples = warmUp(Drifting{}, kResting, 15);
    samples[10].temperatureC = std::nan("");
    samples[20].acceleration.x() = INFINITY;
    ThermalFitOptions fine;
    fine.binC = 1e-6;
    const auto fit = fitThermalDrift(samples, kAmbientC, fine);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_EQ(fit->dropped, 2u);
    EXPECT_LE(fit->bins, 4096u);
}

TEST(Thermal, WarnsWhenTheRecordingDoesNotReachTheCalibrationTemperature) {
    const auto fit = fitThermalDrift(warmUp(Drifting{}, kResting, 15), kAmbientC - 5);
    ASSERT_TRUE(fit) << fit.error().message;
    ASSERT_EQ(fit->warnings.size(), 1u);
    EXPECT_NE(fit->warnings[0].find("cannot be tied by measurement"), std::string::npos)
        << fit->warnings[0];
    EXPECT_FALSE(fit->tied);
}

// Issue 26: about 200 s of a board resting in the cold, -18.2 to -13.5 degC,
// calibrated at 25 degC.  The curvature fitted over 4.7 degC, extrapolated
// by 39 degC, once corrected 140 mg at the calibration's temperature.
std::vector<ThermalSample> coldRecording(const Drifting& sensor) {
    std::mt19937 rng(26);
    std::vector<ThermalSample> samples;
    for (int i = 0; i < 200 * 50; ++i) {
        const double c = -18.2 + 4.7 * i / (200.0 * 50 - 1);
        samples.push_back({c, sensor.read(kResting.normalized() * kStandardGravity, c, rng)});
    }
    return samples;
}

void expectWithinTheEnvelope(const ThermalDrift& drift) {
    const Vec3 largest = drift.largestCorrection() / kMilliG;
    EXPECT_LE(largest[0], 35.0);
    EXPECT_LE(largest[1], 35.0);
    EXPECT_LE(largest[2], 60.0);
    for (double c = -40; c <= 125; c += 0.5) {
        const Vec3 correction = (drift.offsetAt(c) - drift.offsetAt(drift.referenceC)) / kMilliG;
        EXPECT_LE(std::abs(correction[0]), 35.0) << c;
        EXPECT_LE(std::abs(correction[1]), 35.0) << c;
        EXPECT_LE(std::abs(correction[2]), 60.0) << c;
    }
}

TEST(Thermal, AShortColdRecordingIsRefusedBeyondTheDatasheetEnvelope) {
    Drifting sensor;
    sensor.quadraticMgPerC2 = {0.01, 0.1, 0.02};
    ThermalFitOptions options;
    options.minSpanC = 4;
    const auto fit = fitThermalDrift(coldRecording(sensor), kAmbientC, options);
    ASSERT_FALSE(fit) << "corrects " << (fit->drift.largestCorrection() / kMilliG).transpose()
                      << " mg";
    const std::string& why = fit.error().message;
    EXPECT_NE(why.find("refused"), std::string::npos) << why;
    EXPECT_NE(why.find("35 mg"), std::string::npos) << why;
    EXPECT_NE(why.find("PS-MPU-6000A"), std::string::npos) << why;
    EXPECT_NE(why.find("record while the board warms or cools through 25.0 degC"),
              std::string::npos)
        << why;
}

TEST(Thermal, AShortColdRecordingWithinTheEnvelopeIsAStraightLineAndSaysSo) {
    Drifting sensor;
    sensor.linearMgPerC = {0.3, -0.2, 0.5};
    sensor.quadraticMgPerC2 = {0, 0, 0.002};
    ThermalFitOptions options;
    options.minSpanC = 4;
    const auto fit = fitThermalDrift(coldRecording(sensor), kAmbientC, options);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_FALSE(fit->tied);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(fit->drift.degree[a], 1u) << a;
        EXPECT_EQ(fit->drift.coefficients[a][1], 0.0) << a;
    }
    expectWithinTheEnvelope(fit->drift);
    ASSERT_FALSE(fit->warnings.empty());
    EXPECT_NE(fit->warnings.back().find("cannot be tied by measurement"), std::string::npos);
}

// A recording that reaches T0 is tied there and keeps its curvature.
TEST(Thermal, ARecordingThroughTheCalibrationTemperatureIsTied) {
    Drifting sensor;
    sensor.quadraticMgPerC2 = {0, 0, 0.06};
    const auto fit = fitThermalDrift(warmUp(sensor, kResting, 15, 2), kAmbientC + 0.5);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_TRUE(fit->tied);
    EXPECT_EQ(fit->drift.degree[2], 2u);
}

TEST(Thermal, TheEnvelopeTableNamesItsSource) {
    const ThermalEnvelope& mpu = thermalEnvelopeFor("mpu6050");
    EXPECT_EQ(mpu.chip, "mpu6050");
    EXPECT_NEAR(mpu.maxOffsetChange[0] / kMilliG, 35, 1e-9);
    EXPECT_NEAR(mpu.maxOffsetChange[2] / kMilliG, 60, 1e-9);
    EXPECT_NE(mpu.source.find("PS-MPU-6000A"), std::string_view::npos);
    EXPECT_EQ(&thermalEnvelopeFor("unknown-part"), &mpu);
    ThermalDrift drift;
    drift.referenceC = 25;
    drift.minC = -18;
    drift.maxC = 25;
    drift.coefficients[1] = {1.0 * kMilliG, 0};
    const auto beyond = checkThermalEnvelope(drift, mpu);
    ASSERT_TRUE(beyond);
    EXPECT_NE(beyond->find("y offset by 43.0 mg at -18.0 degC"), std::string::npos) << *beyond;
    drift.coefficients[1] = {0.5 * kMilliG, 0};
    EXPECT_FALSE(checkThermalEnvelope(drift, mpu));
}

// The gyro's bias b(T) (issue 24, item 3): the same model and fit in
// rad/s, bounded by its own row of the table.
TEST(Thermal, TheGyroHasItsOwnEnvelopeRow) {
    const ThermalEnvelope& gyro = thermalEnvelopeFor("mpu6050", ThermalSensor::Gyroscope);
    EXPECT_EQ(gyro.sensor, ThermalSensor::Gyroscope);
    EXPECT_NEAR(gyro.maxOffsetChange[1] / kThermalDegreePerSecond, 20, 1e-9);
    EXPECT_EQ(gyro.fromC, -40);
    EXPECT_EQ(gyro.toC, 85);
    EXPECT_NE(gyro.source.find("PS-MPU-6000A-00 rev 3.4, section 6.1"), std::string_view::npos);
    EXPECT_EQ(&thermalEnvelopeFor("unknown-part", ThermalSensor::Gyroscope), &gyro);
    EXPECT_NE(&thermalEnvelopeFor("mpu6050"), &gyro); // the accelerometer's stays its own
    ThermalDrift drift;
    drift.referenceC = 25;
    drift.minC = -15;
    drift.maxC = 25;
    drift.coefficients[2] = {0.6 * kThermalDegreePerSecond, 0}; // 24 deg/s at -15 degC
    const auto beyond = checkThermalEnvelope(drift, gyro);
    ASSERT_TRUE(beyond);
    EXPECT_NE(beyond->find("z bias by 24.00 deg/s at -15.0 degC"), std::string::npos) << *beyond;
    EXPECT_NE(beyond->find("+-20 deg/s over -40..85 degC"), std::string::npos) << *beyond;
    drift.coefficients[2] = {0.4 * kThermalDegreePerSecond, 0};
    EXPECT_FALSE(checkThermalEnvelope(drift, gyro));
}

// A warm-up of 15 degC, the gyro at rest reading its bias plus
// 0.05/-0.03/0.1 deg/s per degC and the datasheet's noise (0.05 deg/s RMS
// at 100 Hz, 50 Hz here).
std::vector<ThermalSample> gyroWarmUp(const Vec3& slopeDegPerSPerC, double noiseDegPerS,
                                      unsigned seed = 3) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, noiseDegPerS * kThermalDegreePerSecond);
    const Vec3 bias = Vec3(1.7, -2.9, 0.8) * kThermalDegreePerSecond;
    std::vector<ThermalSample> samples;
    for (int i = 0; i < 30 * 60 * 50; ++i) {
        const double c = kAmbientC + 15 * (1 - std::exp(-(i / 50.0) / 300.0));
        const Vec3 w = bias + slopeDegPerSPerC * kThermalDegreePerSecond * (c - kAmbientC);
        samples.push_back({c, w + Vec3(noise(rng), noise(rng), noise(rng))});
    }
    return samples;
}

TEST(Thermal, FitsTheGyroBiasAgainstTemperature) {
    const Vec3 slope(0.05, -0.03, 0.1);
    ThermalFitOptions options;
    options.sensor = ThermalSensor::Gyroscope;
    const auto fit = fitThermalDrift(gyroWarmUp(slope, 0.05), kAmbientC, options);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_TRUE(fit->tied);
    for (int a = 0; a < 3; ++a) {
        // 90 000 samples of 0.05 deg/s over 15 degC: the slope to 1e-4 deg/s
        // per degC; 2e-3 leaves room for a spurious quadratic term.
        EXPECT_NEAR(fit->drift.coefficients[a][0] / kThermalDegreePerSecond, slope[a], 2e-3) << a;
        EXPECT_LT(fit->heldOutCompensated[a], 0.2 * fit->heldOutUncompensated[a]) << a;
    }
    EXPECT_TRUE(fit->warnings.empty());
    // Read as the accelerometer's, the same numbers are held to the zero-g
    // envelope and said in mg: the sensor is what chooses.
    EXPECT_NE(thermalEnvelopeFor(options.device, options.sensor).quantity.unit, "mg");
}

TEST(Thermal, AGyroThatWasNotStillIsRefusedInDegreesPerSecond) {
    ThermalFitOptions options;
    options.sensor = ThermalSensor::Gyroscope;
    // One minute in four the board turned at 5 deg/s: whole bins off by
    // that much, far beyond 0.5 deg/s held out.
    auto samples = gyroWarmUp(Vec3(0.05, 0, 0), 0.05);
    for (size_t i = 0; i < samples.size(); ++i)
        if ((i / 3000) % 4 == 1)
            samples[i].acceleration.x() += 5 * kThermalDegreePerSecond;
    const auto fit = fitThermalDrift(samples, kAmbientC, options);
    ASSERT_FALSE(fit);
    EXPECT_NE(fit.error().message.find("deg/s around the drift"), std::string::npos)
        << fit.error().message;
}

} // namespace
} // namespace accel
