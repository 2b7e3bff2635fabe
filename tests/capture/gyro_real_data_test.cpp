// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyroscope's calibration on real recordings (../shared/data/real, see
 * its ORIGIN.md): imu_tk's Intel RealSense T265 session, whose own gyro
 * calibration was published with it, and tomisuarez2's MPU6050, whose moves
 * tilt the board in two planes only.  The figures are measured on moves the
 * fit did not use.
 */
#include <cmath>
#include <numbers>

#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "base/unique_fd.h"
#include "capture/calibrate.h"
#include "capture/gyro_recording.h"
#include "capture/noise_recording.h"
#include "capture/recording.h"

namespace accel {
namespace {

std::string dataPath(const std::string& name) {
    return std::string(ACCELCAL_REAL_DATA) + "/" + name;
}

// The recordings live outside the source tree; without them this suite has
// tested nothing, so it fails (never skips) and says where it looked.
Recording readRecordingAt(const std::string& name) {
    UniqueFd fd(open(dataPath(name).c_str(), O_RDONLY | O_CLOEXEC));
    if (!fd.valid()) {
        ADD_FAILURE() << "cannot read " << dataPath(name)
                      << ": the real-data suite needs the recordings (meson -Dreal-data-dir=DIR)";
        return {};
    }
    auto recording = readRecording(fd.get());
    if (!recording) {
        ADD_FAILURE() << recording.error().message;
        return {};
    }
    return std::move(*recording);
}

void readGyroAt(const std::string& name, Recording& recording) {
    UniqueFd fd(open(dataPath(name).c_str(), O_RDONLY | O_CLOEXEC));
    ASSERT_TRUE(fd.valid()) << "cannot read " << dataPath(name);
    auto read = readGyroRecording(fd.get(), recording);
    ASSERT_TRUE(read) << read.error().message;
}

struct Calibrated {
    CalibrationReport accel;
    GyroRecordingResult gyro;
};

// The whole offline pipeline, as `calib-wizard fit --gyro` runs it.
Calibrated calibrateBoth(const Recording& recording, const IntervalOptions& intervals,
                         const GyroRecordingOptions& gyroOptions) {
    Calibrated out;
    auto capture = captureFromRecording(recording, kMpu6050Scale2g, intervals);
    EXPECT_TRUE(capture) << capture.error().message;
    if (!capture)
        return out;
    auto accel = calibrate(*capture, CalibrateOptions{});
    EXPECT_TRUE(accel) << (accel ? "" : accel.error().reason);
    if (!accel)
        return out;
    out.accel = *accel;
    const auto rests = findStillIntervals(recording.counts, recording.rateHz, intervals);
    const CalibrationReport& report = out.accel;
    auto gyro = calibrateGyroFromRecording(
        recording, rests,
        [&](const Vec3& raw) {
            return report.fit.model.correct((raw - Vec3::Constant(report.countOffset)) *
                                            report.scale);
        },
        gyroOptions);
    EXPECT_TRUE(gyro) << gyro.error().message;
    if (gyro)
        out.gyro = *gyro;
    return out;
}

/*
 * imu_tk's run on the T265 (t265_imu_tk_run.log_reported): w = T K (v - b)
 * with T = [[1, 0.0141865, -0.0365638], [-0.0195891, 1, -0.00691532],
 * [0.0386539, 0.0134009, 1]], K = diag(1.00051, 0.999542, 0.99792) and b from
 * the first 50 s; its Ceres cost over 40 moves went from 0.0563 to 0.0151,
 * about 3.0 to 1.6 degrees RMS per move.
 *
 * What this pipeline measures on the same session (43 moves): 2.72 degrees
 * RMS uncorrected, 2.59 after the fit on the moves fitted, and 3.2 on the
 * moves each half of the fit did not see.  With residuals that large the
 * standard errors exceed the limits (y's scale 0.6 %, the misalignment terms
 * 0.4-0.5 degrees), the scales agree with imu_tk's to 0.4 %, and imu_tk's
 * own T and K do not turn these moves better either (docs/calibration.md,
 * "The gyroscope from a recording").
 * So the fit is reported and, since it does not beat the uncorrected gyro on
 * moves it did not use, not applied: that refusal is what is checked, with
 * the bias, which agrees with imu_tk's.
 */
TEST(RealGyro, T265BiasMatchesImuTkAndAFitThatDoesNotHoldOutIsNotApplied) {
    Recording recording = readRecordingAt("imu_tk_t265/t265_acc.mat");
    ASSERT_FALSE(recording.counts.empty());
    readGyroAt("imu_tk_t265/t265_gyr.mat", recording);
    EXPECT_NEAR(recording.rateHz, 199.8, 0.2); // times printed to 0.01 s at 200 Hz
    IntervalOptions intervals = intervalOptionsFor(recording);
    intervals.initStaticSeconds = 50;
    GyroRecordingOptions options;
    options.units = GyroUnits::RadiansPerSecond;
    const Calibrated c = calibrateBoth(recording, intervals, options);
    const GyroRecordingResult& g = c.gyro;
    ASSERT_GT(g.rests, 30u);

    const Vec3 k(1.00051, 0.999542, 0.99792);
    const Vec3 b(0.00335198, -0.00136361, -0.00353717);
    // The bias: ours over every rest, theirs over the first 50 s; 0.04 deg/s.
    EXPECT_LT((g.bias - b).cwiseAbs().maxCoeff(), 7e-4);
    RecordProperty("scale", fmt::format("{:.5f} {:.5f} {:.5f}", g.fit.model.scale(0),
                                        g.fit.model.scale(1), g.fit.model.scale(2)));
    for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(g.fit.model.scale(a), k(a), 5e-3) << "axis " << a;
    EXPECT_TRUE(g.fit.converged);

    ASSERT_TRUE(g.heldOut);
    RecordProperty("held_out_deg", std::to_string(g.heldOut->rmsErrorDegrees));
    RecordProperty("held_out_uncorrected_deg",
                   std::to_string(g.heldOut->rmsErrorUncorrectedDegrees));
    // Uncorrected, this gyro is already good to a few degrees per move.
    EXPECT_LT(g.heldOut->rmsErrorUncorrectedDegrees, 3.5);
    EXPECT_EQ(g.scaleApplies, g.fit.determined && g.heldOut->rmsErrorDegrees <
                                                      g.heldOut->rmsErrorUncorrectedDegrees);
    EXPECT_FALSE(g.scaleApplies) << g.verdict;
    EXPECT_TRUE(g.verdict.starts_with("not applied: ")) << g.verdict;
}

/*
 * tomisuarez2's MPU6050 (counts at +-250 deg/s): ten rests, the tilts in the
 * y-z and x-z planes only (ORIGIN.md).  There is too little turning about
 * z to fit its scale, and the fit says so rather than guess.
 */
TEST(RealGyro, Mpu6050TiltsInTwoPlanesAreSaidToBeUndetermined) {
    const Recording recording = readRecordingAt("mpu6050_tomisuarez2/example_data_calibration.csv");
    ASSERT_EQ(recording.gyro.size(), recording.counts.size());
    const Calibrated c = calibrateBoth(recording, intervalOptionsFor(recording), {});
    const GyroRecordingResult& g = c.gyro;
    EXPECT_EQ(g.scaling.units, GyroUnits::Counts);
    ASSERT_FALSE(g.scaling.warnings.empty()); // the units and the range were guessed, and said
    // The bias at rest: a few deg/s, as MPU6050s have out of the box.
    EXPECT_LT(g.bias.norm(), 10 * std::numbers::pi / 180);
    EXPECT_GT(g.bias.norm(), 0.1 * std::numbers::pi / 180);
    EXPECT_FALSE(g.fit.determined);
    bool namesZ = false;
    for (const std::string& what : g.fit.undetermined)
        namesZ |= what.starts_with("the scale of z");
    EXPECT_TRUE(namesZ);
}

/*
 * tomisuarez2's 100 s still capture of the same MPU6050: its noise beside
 * PS-MPU-6000A's figures.  The datasheet gives 400 ug/sqrt(Hz) and
 * 0.005 deg/s/sqrt(Hz) (0.3 deg/sqrt(h)) as typical; this board measures
 * 340-505 ug/sqrt(Hz) and 0.45-0.66 deg/sqrt(h), with bias instability of
 * 7-17 deg/h, what MPU6050 users report.
 */
TEST(RealGyro, Mpu6050StillCaptureNoiseIsNearTheDatasheet) {
    const Recording recording = readRecordingAt("mpu6050_tomisuarez2/imu_static_test.csv");
    ASSERT_EQ(recording.gyro.size(), recording.counts.size());
    auto report = noiseFromRecording(recording, {});
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_GT(double(report->still.size()) / recording.rateHz, 90.0);
    ASSERT_TRUE(report->gyro);
    EXPECT_EQ(report->gyroScaling->units, GyroUnits::Counts); // whole numbers
    const nlohmann::json json = noiseReportToJson(*report);
    for (size_t a = 0; a < 3; ++a) {
        const auto& accel = json["accel"]["axes"][a];
        const auto& gyro = json["gyro"]["axes"][a];
        RecordProperty(fmt::format("accel_{}_ug_per_sqrt_hz", "xyz"[a]),
                       std::to_string(accel["white_noise_ug_per_sqrt_hz"].get<double>()));
        RecordProperty(fmt::format("gyro_{}_deg_per_sqrt_h", "xyz"[a]),
                       std::to_string(gyro["white_noise"].get<double>()));
        EXPECT_GT(accel["white_noise_ug_per_sqrt_hz"].get<double>(), 200);
        EXPECT_LT(accel["white_noise_ug_per_sqrt_hz"].get<double>(), 800);
        EXPECT_GT(gyro["white_noise"].get<double>(), 0.15);
        EXPECT_LT(gyro["white_noise"].get<double>(), 1.5);
        EXPECT_GT(gyro["bias_instability"].get<double>(), 1);
        EXPECT_LT(gyro["bias_instability"].get<double>(), 100);
    }
}

/*
 * The T265's first 50 s are still (imu_tk's convention): the recording
 * moves after, so the longest rest is measured, and said.
 */
TEST(RealGyro, T265NoiseFromItsInitialRest) {
    Recording recording = readRecordingAt("imu_tk_t265/t265_acc.mat");
    ASSERT_FALSE(recording.counts.empty());
    readGyroAt("imu_tk_t265/t265_gyr.mat", recording);
    NoiseOptions options;
    options.gyro.units = GyroUnits::RadiansPerSecond;
    auto report = noiseFromRecording(recording, options);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_GT(double(report->still.size()) / recording.rateHz, 40.0);
    EXPECT_LT(double(report->still.end) / recording.rateHz, 70.0);
    ASSERT_FALSE(report->warnings.empty());
    EXPECT_TRUE(report->warnings.front().starts_with("measured the longest rest"));
    ASSERT_TRUE(report->gyro);
    for (const fit::NoiseFigures& f : *report->gyro) {
        EXPECT_GT(f.whiteNoise, 0);
        EXPECT_GT(f.biasInstability, 0);
    }
}

} // namespace
} // namespace accel
