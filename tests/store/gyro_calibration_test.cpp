// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyro's bias in the calibration store (store/gyro_calibration.h): a
 * [gyro] section in format accelcal-calibration/2, exact round trips, and
 * every file written before it (format /1) still loading as it did.
 */
#include <string>

#include <gtest/gtest.h>

#include "store/calibration_store.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;

// A file as accelcald wrote it before the gyro, byte for byte.
constexpr const char* kTodaysFile =
    "# accelcal calibration, written by accelcald (docs/configuration.md).\n"
    "# A = S (V - O): V = raw counts x scale (m/s^2), O in m/s^2, S dimensionless.\n"
    "# The corrected frame is the sensor's own, up to a small rotation.\n"
    "[calibration]\n"
    "format = accelcal-calibration/1\n"
    "id = 0123456789abcdef0123456789abcdef\n"
    "device = mpu6050\n"
    "created = 2026-12-12T10:27:01.123456Z\n"
    "method = gauss-newton/9\n"
    "scale = 0.000598\n"
    "gravity = 9.80665\n"
    "temperature = 31.25\n"
    "S.row0 = 1.0012 3e-04 -2e-04\n"
    "S.row1 = 3e-04 0.9987 1e-04\n"
    "S.row2 = -2e-04 1e-04 1.0023\n"
    "O = 0.05 -0.12 0.31\n"
    "\n"
    "[metrics]\n"
    "conditioning = 3.7\n"
    "residual_rms = 0.0012\n";

CalibrationRecord withGyro() {
    CalibrationRecord r = sampleRecord();
    GyroCalibration g;
    g.bias << 0.026179938779914945, -0.04014257279586957, 0.013962634015954637;
    g.biasStderr << 4.1e-05, 3.0000000000000001e-05, 5.123e-05;
    g.poses = 9;
    r.gyro = g;
    return r;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

TEST(GyroStore, TodaysFileLoadsAsItDid) {
    Result<CalibrationRecord> r = parseCalibration(kTodaysFile);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_FALSE(r->gyro);
    EXPECT_EQ(r->model.O, Vec3(0.05, -0.12, 0.31));
    EXPECT_EQ(r->temperatureC, 31.25);
    // And a record without a gyro is written exactly as it was: format /1.
    EXPECT_EQ(formatCalibration(*r), kTodaysFile);
}

TEST(GyroStore, BiasRoundTripsExactlyInFormatTwo) {
    const CalibrationRecord record = withGyro();
    const std::string text = formatCalibration(record);
    EXPECT_NE(text.find("format = accelcal-calibration/2\n"), std::string::npos);
    EXPECT_NE(text.find("\n[gyro]\nbias = 0.026179938779914945 -0.04014257279586957 "
                        "0.013962634015954637\nbias_stderr = 4.1e-05 3e-05 5.123e-05\n"
                        "poses = 9\n"),
              std::string::npos)
        << text;
    Result<CalibrationRecord> back = parseCalibration(text);
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_TRUE(back->gyro);
    EXPECT_TRUE(sameRecord(*back, record));
}

TEST(GyroStore, FormatTwoWithoutAGyroLoads) {
    const std::string text =
        replaced(kTodaysFile, "accelcal-calibration/1", "accelcal-calibration/2");
    Result<CalibrationRecord> r = parseCalibration(text);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_FALSE(r->gyro);
}

TEST(GyroStore, GyroSectionNeedsFormatTwo) {
    const std::string text =
        replaced(formatCalibration(withGyro()), "accelcal-calibration/2", "accelcal-calibration/1");
    Result<CalibrationRecord> r = parseCalibration(text);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("unknown section [gyro]"), std::string::npos)
        << r.error().message;
}

TEST(GyroStore, LaterFormatsAreRefusedByName) {
    Result<CalibrationRecord> r =
        parseCalibration(replaced(kTodaysFile, "accelcal-calibration/1", "accelcal-calibration/3"));
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("not supported"), std::string::npos) << r.error().message;
}

TEST(GyroStore, BadGyroSectionsAreRefusedWithTheLine) {
    const std::string good = formatCalibration(withGyro());
    const std::string bias = "bias = 0.026179938779914945 -0.04014257279586957 "
                             "0.013962634015954637";
    const std::string stderrLine = "bias_stderr = 4.1e-05 3e-05 5.123e-05";
    // [metrics] has a "poses" too: the gyro's is the one after its stderr.
    const std::string kPoses = "5.123e-05\nposes = 9";
    const struct {
        std::string from, to, why;
    } cases[] = {
        {bias, "bias = 2 0 0", "bias 2 rad/s is not within"},
        {bias, "bias = nan 0 0", "not a finite number"},
        {bias, "bias = 0 0", "expected 3 numbers"},
        {stderrLine, "bias_stderr = -1e-05 0 0", "bias_stderr -1e-05"},
        {kPoses, "5.123e-05\nposes = 1", "poses: '1' is not a pose count"},
        {kPoses, "5.123e-05\nposes = 9x", "poses: '9x'"},
        {kPoses, "5.123e-05\nposes = 9\nbias = 0 0 0", "given twice"},
        {kPoses, "5.123e-05\nposes = 9\nscale = 1", "unknown key 'scale' in [gyro]"},
        {kPoses, "5.123e-05\n", "[gyro] poses is missing"},
    };
    for (const auto& c : cases) {
        Result<CalibrationRecord> r = parseCalibration(replaced(good, c.from, c.to));
        ASSERT_FALSE(r) << c.to;
        EXPECT_NE(r.error().message.find(c.why), std::string::npos)
            << c.to << ": " << r.error().message;
    }
}

TEST(GyroStore, InvalidRecordsAreNeverWritten) {
    CalibrationRecord r = withGyro();
    r.gyro->bias.x() = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(validateCalibration(r));
    r = withGyro();
    r.gyro->poses = 0;
    EXPECT_FALSE(validateCalibration(r));
    EXPECT_TRUE(validateCalibration(withGyro()));
}

} // namespace
} // namespace accel
