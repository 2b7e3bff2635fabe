// SPDX-License-Identifier: LGPL-2.1-or-later
// The gyro's bias against temperature in the store (issue 24, item 3): its
// own [gyro-thermal] section, the keys and rules of [thermal] in rad/s, held
// to the MPU6050's ZRO envelope when written and when loaded.
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "store/calibration_store.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;

constexpr double kDegPerS = std::numbers::pi / 180;

// A calibration made at `celsius`, and its file's text.
CalibrationRecord recordAt(double celsius) {
    CalibrationRecord record = sampleRecord();
    record.temperatureC = celsius;
    return record;
}

ThermalDrift gyroDrift() {
    ThermalDrift drift;
    drift.referenceC = 31.4;
    drift.minC = 24.75;
    drift.maxC = 45.5;
    // 0.05, -0.02, 0.08 deg/s per degC and a little curvature on z: a real
    // MPU6050's size, awkward numbers for the round trip.
    drift.coefficients = {
        {{0.05 * kDegPerS, 0}, {-0.02 * kDegPerS, 0}, {0.08 * kDegPerS, 1e-3 * kDegPerS}}};
    drift.degree = {1, 1, 2};
    return drift;
}

TEST(GyroThermalStore, HasItsOwnSectionAndRoundTripsExactly) {
    CalibrationRecord record = recordAt(31.4);
    // Without it, the file is what it was: no section, nothing else moved.
    const std::string before = formatCalibration(record);
    EXPECT_EQ(before.find("[gyro-thermal]"), std::string::npos);
    record.gyroThermal = gyroDrift();
    const std::string text = formatCalibration(record);
    ASSERT_EQ(text.substr(0, before.size()), before);
    EXPECT_NE(text.find("\n[gyro-thermal]\nreference = 31.4\nrange = 24.75 45.5\nc1 = "),
              std::string::npos)
        << text;
    auto parsed = parseCalibration(text);
    ASSERT_TRUE(parsed) << parsed.error().message;
    EXPECT_TRUE(sameRecord(*parsed, record));
    ASSERT_TRUE(parsed->gyroThermal);
    EXPECT_TRUE(test::sameThermal(parsed->gyroThermal, record.gyroThermal));
    EXPECT_FALSE(parsed->thermal); // the accelerometer's stays its own
    EXPECT_EQ(formatCalibration(*parsed), text);

    // Both models at once, each in its section.
    record.thermal = gyroDrift();
    record.thermal->coefficients = {{{0.5 * kMilliG, 0}, {0, 0}, {0.9 * kMilliG, 0}}};
    record.thermal->degree = {1, 1, 1};
    EXPECT_TRUE(test::readsBackAs(formatCalibration(record), record));
}

// Every outside input is hostile: the section is parsed as strictly as
// [thermal], with the gyro's own bounds.
TEST(GyroThermalStore, HostileSectionsAreRefusedWithTheReason) {
    const std::string head = formatCalibration(recordAt(30));
    const std::string ok = "reference = 30\nrange = 20 40\n";
    for (const auto& [section, why] : std::vector<std::pair<std::string, std::string>>{
             {ok + "c1 = 0 0 0\n", "[gyro-thermal] c2 is missing"},
             {"range = 20 40\nc1 = 0 0 0\nc2 = 0 0 0\n", "[gyro-thermal] reference is missing"},
             {"reference = 30\nrange = 40 20\nc1 = 0 0 0\nc2 = 0 0 0\n", "range increasing"},
             {"reference = 30\nrange = 20 20\nc1 = 0 0 0\nc2 = 0 0 0\n", "range increasing"},
             {"reference = 30\nrange = 20\nc1 = 0 0 0\nc2 = 0 0 0\n", "expected 2 numbers"},
             {"reference = 30\nrange = 20 nan\nc1 = 0 0 0\nc2 = 0 0 0\n", "expected 2 numbers"},
             {"reference = 300\nrange = 20 40\nc1 = 0 0 0\nc2 = 0 0 0\n", "-40..125 degC"},
             {"reference = 30\nrange = -60 40\nc1 = 0 0 0\nc2 = 0 0 0\n", "-40..125 degC"},
             {"reference = inf\nrange = 20 40\nc1 = 0 0 0\nc2 = 0 0 0\n", "not a finite number"},
             // 1.6 deg/s per degC is ten times the datasheet's worst:
             // 0.03 rad/s per degC (1.7 deg/s) is no gyro's drift.
             {ok + "c1 = 0.03 0 0\nc2 = 0 0 0\n", "ten times the datasheet"},
             {ok + "c1 = 0 0 0\nc2 = 0 0 0.003\n", "ten times the datasheet"},
             {ok + "c1 = 0 nan 0\nc2 = 0 0 0\n", "not a finite number"},
             {ok + "c1 = 0 0\nc2 = 0 0 0\n", "expected 3 numbers, got 2"},
             {ok + "c1 = 0 0 0 0\nc2 = 0 0 0\n", "expected 3 numbers, got more"},
             {ok + "c1 = 0 0 x\nc2 = 0 0 0\n", "'x' is not a number"},
             {ok + "c1 = 0 0 0\nc2 = 0 0 0\nc3 = 1 1 1\n", "unknown key 'c3' in [gyro-thermal]"},
             {ok + "c1 = 0 0 0\nc2 = 0 0 0\nc1 = 0 0 0\n", "[gyro-thermal] c1 given twice"},
         }) {
        auto bad = parseCalibration(head + "\n[gyro-thermal]\n" + section);
        ASSERT_FALSE(bad) << section;
        EXPECT_NE(bad.error().message.find(why), std::string::npos)
            << section << " -> " << bad.error().message;
    }
    // The largest coefficients it keeps: just inside the bounds, but beyond
    // the envelope over 30 degC (48 deg/s), so loaded and not applied.
    auto edge = parseCalibration(head + "\n[gyro-thermal]\nreference = 30\nrange = 0 40\n" +
                                 "c1 = 0.0279 0 0\nc2 = 0 0 0.00279\n");
    EXPECT_TRUE(edge && !edge->gyroThermal && !edge->gyroThermalRefused.empty())
        << (edge ? edge->gyroThermalRefused : edge.error().message);
}

// A stored b(T) beyond the MPU6050's datasheet envelope (ZRO variation
// +-20 deg/s over -40..85 degC) is not applied; the calibration stands.
// Storing one is refused.
TEST(GyroThermalStore, AModelBeyondTheZroEnvelopeIsNotApplied) {
    CalibrationRecord record = recordAt(25);
    const std::string head = formatCalibration(record);
    // 1.2 deg/s per degC on y from 5 to 45 degC about 25 degC: 24 deg/s at
    // either end (the first one found is named), beyond +-20 deg/s.
    const std::string section = "\n[gyro-thermal]\nreference = 25\nrange = 5 45\nc1 = 0 " +
                                std::to_string(1.2 * kDegPerS) + " 0\nc2 = 0 0 0\n";
    auto loaded = parseCalibration(head + section);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_FALSE(loaded->gyroThermal);
    EXPECT_NE(loaded->gyroThermalRefused.find("y bias by 24.00 deg/s at 5.0 degC"),
              std::string::npos)
        << loaded->gyroThermalRefused;
    EXPECT_NE(loaded->gyroThermalRefused.find("+-20 deg/s over -40..85 degC"), std::string::npos)
        << loaded->gyroThermalRefused;
    EXPECT_NE(loaded->gyroThermalRefused.find("PS-MPU-6000A"), std::string::npos);
    EXPECT_TRUE(loaded->thermalRefused.empty());
    EXPECT_TRUE(loaded->model.S.isApprox(record.model.S));

    record.gyroThermal = gyroDrift();
    record.gyroThermal->referenceC = 25;
    record.gyroThermal->minC = 5;
    record.gyroThermal->maxC = 45;
    record.gyroThermal->coefficients = {{{0, 0}, {1.2 * kDegPerS, 0}, {0, 0}}};
    record.gyroThermal->degree = {1, 1, 1};
    const auto refused = validateCalibration(record);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("[gyro-thermal] the model is refused"),
              std::string::npos)
        << refused.error().message;
    EXPECT_FALSE(saveCalibration("/nonexistent-dir/never-written.conf", record));
    // Within it (0.5 deg/s per degC, 10 deg/s at either end): written,
    // read back and applied as it was.
    record.gyroThermal->coefficients[1] = {0.5 * kDegPerS, 0};
    EXPECT_TRUE(test::readsBackAs(formatCalibration(record), record));
}

// The accelerometer's bounds are not the gyro's: a coefficient fine for one
// is refused for the other, each naming its own section.
TEST(GyroThermalStore, EachSectionHasItsOwnBounds) {
    const std::string head = formatCalibration(recordAt(30));
    // c1 = 0.05 per degC: 5.1 mg per degC for the accelerometer (within its
    // 9 mg), 2.9 deg/s per degC for the gyro (beyond its 1.6 deg/s).
    const std::string section = "reference = 30\nrange = 29 31\nc1 = 0.05 0 0\nc2 = 0 0 0\n";
    auto accel = parseCalibration(head + "\n[thermal]\n" + section);
    EXPECT_TRUE(accel) << accel.error().message;
    auto gyro = parseCalibration(head + "\n[gyro-thermal]\n" + section);
    ASSERT_FALSE(gyro);
    EXPECT_NE(gyro.error().message.find("[gyro-thermal] a drift coefficient"), std::string::npos)
        << gyro.error().message;
}

} // namespace
} // namespace accel
