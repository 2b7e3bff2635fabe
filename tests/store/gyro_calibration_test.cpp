// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyro in the calibration store (store/gyro_calibration.h): its bias,
 * a [gyro] section in format accelcal-calibration/2, and its scale and
 * misalignment, which make the file /3; exact round trips, every file
 * written before (formats /1 and /2) loading and written as it was, and
 * hostile values refused with the key and the bound.
 */
#include <cerrno>
#include <filesystem>
#include <limits>
#include <span>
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
    // Built in place: copying a GyroCalibration whose optional axes are
    // unset makes g++ 12 at -O1 (the sanitized build) warn that Eigen reads
    // them uninitialised, which it does not.
    GyroCalibration& g = r.gyro.emplace();
    g.bias << 0.026179938779914945, -0.04014257279586957, 0.013962634015954637;
    g.biasStderr << 4.1e-05, 3.0000000000000001e-05, 5.123e-05;
    g.poses = 9;
    return r;
}

CalibrationRecord withGyroAxes() {
    CalibrationRecord r = withGyro();
    GyroAxes axes;
    axes.scale << 1.0213456789012345, 0.97612345678901234, 1.0091;
    axes.misalignment << 1, 0.011234567890123, -0.017, -0.0091, 1, 0.014, 0.019, -0.0103, 1;
    r.gyro->axes = axes;
    return r;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

// A file with the gyro's bias as accelcald wrote it before its scale, byte
// for byte: today's file with a [gyro], format /2.
std::string formatTwoFile() {
    return replaced(kTodaysFile, "accelcal-calibration/1", "accelcal-calibration/2") +
           "\n[gyro]\nbias = 0.0261 -0.0402 0.0139\nbias_stderr = 4e-05 3e-05 5e-05\nposes = 9\n";
}

// `record` is written in `format` with `section` in its text, and reads back
// exactly.
void expectRoundTrip(const CalibrationRecord& record, const std::string& format,
                     const std::string& section) {
    const std::string text = formatCalibration(record);
    EXPECT_NE(text.find("format = " + format + "\n"), std::string::npos) << text;
    EXPECT_NE(text.find(section), std::string::npos) << text;
    Result<CalibrationRecord> back = parseCalibration(text);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_TRUE(sameRecord(*back, record));
}

struct Hostile {
    std::string from, to, why;
    bool withAxes = false; // an edit of the file with T and K (else with the bias alone)
};

// The good file with each case's edit is refused, the message holding its
// `why`.
void expectRefused(const std::string& good, const std::string& goodWithAxes,
                   std::span<const Hostile> cases) {
    for (const Hostile& c : cases) {
        Result<CalibrationRecord> r =
            parseCalibration(replaced(c.withAxes ? goodWithAxes : good, c.from, c.to));
        ASSERT_FALSE(r) << c.to;
        EXPECT_NE(r.error().message.find(c.why), std::string::npos)
            << c.to << ": " << r.error().message;
    }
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
    expectRoundTrip(withGyro(), "accelcal-calibration/2",
                    "\n[gyro]\nbias = 0.026179938779914945 -0.04014257279586957 "
                    "0.013962634015954637\nbias_stderr = 4.1e-05 3e-05 5.123e-05\n"
                    "poses = 9\n");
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
        parseCalibration(replaced(kTodaysFile, "accelcal-calibration/1", "accelcal-calibration/4"));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, -EPROTONOSUPPORT);
    EXPECT_NE(r.error().message.find("format 'accelcal-calibration/4' is not supported (this "
                                     "accelcal reads 'accelcal-calibration/1', "
                                     "'accelcal-calibration/2' and 'accelcal-calibration/3')"),
              std::string::npos)
        << r.error().message;
}

/*
 * Each refused with the key and the bound; for T and K those are what a
 * local user who can write the file (or a broken disk) would put in, values
 * no chip has, and the file is not taken (the daemon keeps what it had:
 * store_faults_test.cpp).  The bounds: the datasheet's +-3 % sensitivity
 * and +-2 % cross-axis, three times over (1 +- 0.1, 0.1).
 */
TEST(GyroStore, BadOrHostileGyroSectionsAreRefusedWithTheKeyAndTheBound) {
    const std::string good = formatCalibration(withGyro());
    const std::string withAxes = formatCalibration(withGyroAxes());
    const std::string bias = "bias = 0.026179938779914945 -0.04014257279586957 "
                             "0.013962634015954637";
    const std::string stderrLine = "bias_stderr = 4.1e-05 3e-05 5.123e-05";
    // [metrics] has a "poses" too: the gyro's is the one after its stderr.
    const std::string kPoses = "5.123e-05\nposes = 9";
    const std::string scale = "scale = 1.0213456789012345 0.9761234567890124 1.0091";
    const std::string row0 = "misalignment.row0 = 1 0.011234567890123 -0.017";
    const std::string row2 = "misalignment.row2 = 0.019 -0.0103 1";
    const Hostile cases[] = {
        {bias, "bias = 2 0 0", "bias 2 rad/s is not within"},
        {bias, "bias = nan 0 0", "not a finite number"},
        {bias, "bias = 0 0", "expected 3 numbers"},
        {stderrLine, "bias_stderr = -1e-05 0 0", "bias_stderr -1e-05"},
        {kPoses, "5.123e-05\nposes = 1", "poses: '1' is not a pose count"},
        {kPoses, "5.123e-05\nposes = 9x", "poses: '9x'"},
        {kPoses, "5.123e-05\nposes = 9\nbias = 0 0 0", "given twice"},
        {kPoses, "5.123e-05\nposes = 9\nscale = 1 1 1",
         "'scale' in [gyro] needs format accelcal-calibration/3"},
        {kPoses, "5.123e-05\nposes = 9\nmisalignment.row0 = 1 0 0",
         "'misalignment.row0' in [gyro] needs format accelcal-calibration/3"},
        {kPoses, "5.123e-05\nposes = 9\nkx = 1", "unknown key 'kx' in [gyro]"},
        {kPoses, "5.123e-05\n", "[gyro] poses is missing"},
        {scale, "scale = 1.2 1 1", "[gyro] scale 1.2 is not within 1 +- 0.1", true},
        {scale, "scale = 1 0.89 1", "[gyro] scale 0.89 is not within 1 +- 0.1", true},
        {scale, "scale = 0 1 1", "[gyro] scale 0 is not within", true},
        {scale, "scale = -1 1 1", "[gyro] scale -1 is not within", true},
        {scale, "scale = 1e308 1 1", "[gyro] scale 1e+308 is not within", true},
        {scale, "scale = nan 1 1", "scale: 'nan' is not a finite number", true},
        {scale, "scale = inf 1 1", "scale: 'inf' is not a finite number", true},
        {scale, "scale = 1 1", "scale: expected 3 numbers, got 2", true},
        {scale, "scale = 1 1 1 1", "scale: expected 3 numbers, got more", true},
        {scale, "scale = 1 one 1", "scale: 'one' is not a number", true},
        {scale + "\n", "", "[gyro] scale is missing", true},
        {row0, "misalignment.row0 = 1 0.5 0", "misalignment.row0: 0.5 is not within +-0.1", true},
        {row0, "misalignment.row0 = 1 -0.11 0", "misalignment.row0: -0.11 is not within +-0.1",
         true},
        {row0, "misalignment.row0 = 2 0 0", "misalignment.row0: 2 on the diagonal, which must be 1",
         true},
        {row2, "misalignment.row2 = 0 0 0.99", "misalignment.row2: 0.99 on the diagonal", true},
        {row2, "misalignment.row2 = 0 0 nan", "misalignment.row2: 'nan' is not a finite number",
         true},
        {row2 + "\n", "", "[gyro] misalignment.row2 is missing", true},
        {row2, row2 + "\nmisalignment.row3 = 0 0 1", "unknown key 'misalignment.row3' in [gyro]",
         true},
        {row2, row2 + "\nscale = 1 1 1", "given twice", true},
    };
    expectRefused(good, withAxes, cases);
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

TEST(GyroStore, FormatTwoLoadsAndIsWrittenAsItWas) {
    Result<CalibrationRecord> r = parseCalibration(formatTwoFile());
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE(r->gyro);
    EXPECT_FALSE(r->gyro->axes);
    EXPECT_EQ(r->gyro->bias, Vec3(0.0261, -0.0402, 0.0139));
    EXPECT_EQ(formatCalibration(*r), formatTwoFile());
}

TEST(GyroStore, ScaleAndMisalignmentRoundTripExactlyInFormatThree) {
    const CalibrationRecord record = withGyroAxes();
    expectRoundTrip(record, "accelcal-calibration/3",
                    "poses = 9\nscale = 1.0213456789012345 0.9761234567890124 1.0091\n"
                    "misalignment.row0 = 1 0.011234567890123 -0.017\n"
                    "misalignment.row1 = -0.0091 1 0.014\n"
                    "misalignment.row2 = 0.019 -0.0103 1\n");
    // T K as the daemon applies it.
    const Mat3 tk = record.gyro->axes->matrix();
    EXPECT_EQ(tk(0, 1), 0.011234567890123 * record.gyro->axes->scale.y());
    EXPECT_EQ(tk(2, 2), 1.0091);
    // The bias alone again: /2, as before.
    CalibrationRecord biasOnly = record;
    biasOnly.gyro->axes.reset();
    EXPECT_NE(formatCalibration(biasOnly).find("format = accelcal-calibration/2\n"),
              std::string::npos);
}

TEST(GyroStore, FormatThreeWithoutAScaleLoads) {
    Result<CalibrationRecord> r = parseCalibration(
        replaced(formatTwoFile(), "accelcal-calibration/2", "accelcal-calibration/3"));
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE(r->gyro);
    EXPECT_FALSE(r->gyro->axes);
}

TEST(GyroStore, RecordsWithScalesNoChipHasAreNeverWritten) {
    CalibrationRecord r = withGyroAxes();
    r.gyro->axes->scale.y() = 1.5;
    EXPECT_FALSE(validateCalibration(r));
    r = withGyroAxes();
    r.gyro->axes->misalignment(1, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(validateCalibration(r));
    r = withGyroAxes();
    r.gyro->axes->misalignment(1, 1) = 1.01;
    EXPECT_FALSE(validateCalibration(r));
    test::TempDir dir;
    const std::string path = dir.file("calibration.conf");
    EXPECT_FALSE(saveCalibration(path, r));
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(validateCalibration(withGyroAxes()));
}

} // namespace
} // namespace accel
