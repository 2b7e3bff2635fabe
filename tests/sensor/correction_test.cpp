// SPDX-License-Identifier: LGPL-2.1-or-later
// The one correction from a driver sample to a reading: V = counts x scale,
// A = S (V - O), then the mount matrix when asked for.
#include <array>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "sensor/correction.h"

namespace accel {
namespace {

Sample sampleOf(int16_t x, int16_t y, int16_t z, int64_t t = 123) {
    Sample s;
    s.counts = {x, y, z};
    s.timestampNs = t;
    return s;
}

TEST(Correction, IdentityGivesCountsTimesScale) {
    const Correction c{0.000598, {}, nullptr};
    const Reading r = c.apply(sampleOf(100, -200, 16384, 42), 7);
    EXPECT_EQ(r.seq, 7u);
    EXPECT_EQ(r.timestampNs, 42);
    EXPECT_EQ(r.counts, (std::array<int16_t, 3>{100, -200, 16384}));
    EXPECT_DOUBLE_EQ(r.raw[0], 100 * 0.000598);
    EXPECT_DOUBLE_EQ(r.raw[1], -200 * 0.000598);
    EXPECT_DOUBLE_EQ(r.raw[2], 16384 * 0.000598);
    EXPECT_EQ(r.corrected, r.raw);
}

TEST(Correction, GyroIsCountsTimesItsScaleLessTheBias) {
    Correction c{0.000598, {}, nullptr};
    Sample s = sampleOf(0, 0, 16384);
    EXPECT_FALSE(c.apply(s, 1).gyro); // no gyro in the sample
    s.gyroCounts = std::array<int16_t, 3>{25, -38, 1000};
    EXPECT_FALSE(c.apply(s, 1).gyro); // no gyro scale: the device has none
    c.gyroScale = 0.001064724;
    Reading r = c.apply(s, 1);
    ASSERT_TRUE(r.gyro);
    EXPECT_DOUBLE_EQ((*r.gyro)[2], 1000 * 0.001064724); // uncalibrated: the chip's own
    const Vec3 bias(0.0266, -0.0405, 0.001);
    c.gyroBias = &bias;
    r = c.apply(s, 1);
    ASSERT_TRUE(r.gyro);
    EXPECT_DOUBLE_EQ((*r.gyro)[0], 25 * 0.001064724 - 0.0266);
    EXPECT_DOUBLE_EQ((*r.gyro)[1], -38 * 0.001064724 + 0.0405);
    EXPECT_DOUBLE_EQ((*r.gyro)[2], 1000 * 0.001064724 - 0.001);
    // The accelerometer is untouched by it.
    EXPECT_DOUBLE_EQ(r.corrected[2], 16384 * 0.000598);
}

TEST(Correction, AppliesTheModel) {
    CalibrationModel model;
    model.S << 1.02, 0.01, 0, 0.01, 0.98, 0, 0, 0, 1.0;
    model.O << 0.1, -0.2, 0.3;
    const Correction c{0.001, model, nullptr};
    const Reading r = c.apply(sampleOf(1000, 2000, 3000), 1);
    // S (V - O) by hand: V = (1, 2, 3), V - O = (0.9, 2.2, 2.7).
    EXPECT_NEAR(r.corrected[0], 1.02 * 0.9 + 0.01 * 2.2, 1e-12);
    EXPECT_NEAR(r.corrected[1], 0.01 * 0.9 + 0.98 * 2.2, 1e-12);
    EXPECT_NEAR(r.corrected[2], 2.7, 1e-12);
    EXPECT_NEAR(r.raw[0], 1.0, 1e-12); // raw stays uncalibrated
}

TEST(Correction, MountMatrixIsRowMajorAndAppliedAfterTheModel) {
    CalibrationModel model;
    model.O << 1, 0, 0;
    // Rows: x' = y, y' = -x, z' = z (the driver's "0, 1, 0; -1, 0, 0; 0, 0, 1").
    const std::array<double, 9> mount{0, 1, 0, -1, 0, 0, 0, 0, 1};
    const Correction c{1.0, model, &mount};
    const Reading r = c.apply(sampleOf(3, 5, 7), 1);
    // A = S (V - O) = (2, 5, 7); rotated: (5, -2, 7).
    EXPECT_DOUBLE_EQ(r.corrected[0], 5);
    EXPECT_DOUBLE_EQ(r.corrected[1], -2);
    EXPECT_DOUBLE_EQ(r.corrected[2], 7);
    EXPECT_EQ(r.raw, (std::array<double, 3>{3, 5, 7}));
}

TEST(Correction, CarriesTheTemperatureOrItsAbsence) {
    const Correction c{0.001, CalibrationModel{}, nullptr};
    Sample s = sampleOf(1, 2, 3);
    EXPECT_TRUE(std::isnan(c.apply(s, 1).temperatureC)); // a device without the channel
    s.temperatureC = 31.25;
    EXPECT_EQ(c.apply(s, 2).temperatureC, 31.25);
}

TEST(Correction, ThermalDriftIsAppliedAtEachSamplesTemperature) {
    // O(T) = O + c1 (T - 30) per axis, the calibration made at 32 degC.
    ThermalDrift drift;
    drift.referenceC = 30;
    drift.minC = 20;
    drift.maxC = 50;
    drift.coefficients = {{{0.01, 0}, {-0.02, 0}, {0.005, 0.001}}};
    Correction c{0.001, CalibrationModel{}, nullptr};
    c.model.O = Vec3(0.1, 0.2, 0.3);
    c.thermal = &drift;
    c.calibrationTemperatureC = 32;
    Sample s = sampleOf(1000, 2000, 3000);
    s.temperatureC = 42;
    const Reading r = c.apply(s, 1);
    // d(42) - d(32): x 0.01 x 10, y -0.02 x 10, z 0.005 x 10 + 0.001 (144 - 4).
    EXPECT_NEAR(r.corrected[0], 1 - 0.1 - 0.1, 1e-12);
    EXPECT_NEAR(r.corrected[1], 2 - 0.2 + 0.2, 1e-12);
    EXPECT_NEAR(r.corrected[2], 3 - 0.3 - 0.05 - 0.14, 1e-12);
    // Beyond the fitted range d is held at its edge: 60 degC reads as 50.
    s.temperatureC = 60;
    EXPECT_NEAR(c.apply(s, 2).corrected[0], 1 - 0.1 - 0.18, 1e-12);
    // No temperature (or no drift): O alone.
    s.temperatureC = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NEAR(c.apply(s, 3).corrected[0], 0.9, 1e-12);
    c.thermal = nullptr;
    s.temperatureC = 42;
    EXPECT_NEAR(c.apply(s, 4).corrected[0], 0.9, 1e-12);
}

// The gyro's b(T) (issue 24, item 3): the bias subtracted is b + d(T) - d(Tb)
// at the sample's temperature, Tb where b was measured.
TEST(Correction, GyroThermalDriftIsAppliedAtEachSamplesTemperature) {
    ThermalDrift drift; // rad/s per degC about 25 degC
    drift.referenceC = 25;
    drift.minC = 20;
    drift.maxC = 50;
    drift.coefficients = {{{0.001, 0}, {-0.002, 0}, {0.0005, 1e-5}}};
    Correction c{0.001, CalibrationModel{}, nullptr};
    c.gyroScale = 0.001;
    const Vec3 bias(0.02, -0.03, 0.01);
    c.gyroBias = &bias;
    c.gyroThermal = &drift;
    c.gyroBiasTemperatureC = 30;
    Sample s = sampleOf(0, 0, 1000);
    s.gyroCounts = std::array<int16_t, 3>{100, 200, 300};
    s.temperatureC = 40;
    const Reading r = c.apply(s, 1);
    ASSERT_TRUE(r.gyro);
    // d(40) - d(30): x 0.001 x 10, y -0.002 x 10, z 0.0005 x 10 + 1e-5 (225 - 25).
    EXPECT_NEAR((*r.gyro)[0], 0.1 - 0.02 - 0.01, 1e-12);
    EXPECT_NEAR((*r.gyro)[1], 0.2 + 0.03 + 0.02, 1e-12);
    EXPECT_NEAR((*r.gyro)[2], 0.3 - 0.01 - 0.005 - 0.002, 1e-12);
    // The accelerometer is untouched by it.
    EXPECT_NEAR(r.corrected[2], 1.0, 1e-12);
    // At Tb itself nothing is added; beyond the range d is held at its edge.
    s.temperatureC = 30;
    EXPECT_NEAR((*c.apply(s, 2).gyro)[0], 0.1 - 0.02, 1e-12);
    s.temperatureC = 70;
    EXPECT_NEAR((*c.apply(s, 3).gyro)[0], 0.1 - 0.02 - 0.02, 1e-12);
    // Tb unknown: the model's own reference, where d is zero.
    c.gyroBiasTemperatureC = std::numeric_limits<double>::quiet_NaN();
    s.temperatureC = 40;
    EXPECT_NEAR((*c.apply(s, 4).gyro)[0], 0.1 - 0.02 - 0.015, 1e-12);
    // No temperature, or no model: b alone.
    s.temperatureC = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NEAR((*c.apply(s, 5).gyro)[0], 0.1 - 0.02, 1e-12);
    c.gyroThermal = nullptr;
    s.temperatureC = 40;
    EXPECT_NEAR((*c.apply(s, 6).gyro)[0], 0.1 - 0.02, 1e-12);
}

// The gyro's T K (issue 24, item 4): W = T K (v - b), the bias off first,
// the chip's own output kept beside it.
TEST(Correction, GyroScaleAndMisalignmentComeAfterTheBias) {
    Correction c;
    c.scale = 0.000598;
    c.gyroScale = 0.001;
    const Vec3 bias(0.02, -0.03, 0.01);
    c.gyroBias = &bias;
    c.gyroAxes = (Mat3() << 1.02, 0.01, 0, -0.02, 0.98, 0.005, 0, 0.03, 1.01).finished();
    Sample s = sampleOf(0, 0, 16384);
    s.gyroCounts = std::array<int16_t, 3>{100, -200, 300};
    const Reading r = c.apply(s, 1);
    ASSERT_TRUE(r.gyro);
    const Vec3 want = *c.gyroAxes * (Vec3(0.1, -0.2, 0.3) - bias);
    for (int a = 0; a < 3; ++a)
        EXPECT_NEAR((*r.gyro)[size_t(a)], want(a), 1e-15) << a;
    EXPECT_NEAR((*r.gyro)[0], 1.02 * 0.08 + 0.01 * -0.17, 1e-15);
    EXPECT_DOUBLE_EQ(r.gyroRaw[1], -0.2); // the chip's own, nothing applied
}

} // namespace
} // namespace accel
