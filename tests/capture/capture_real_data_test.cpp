// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Real recorded sensor data (../shared/data/real, see its ORIGIN.md): the
 * pipeline must do on real recordings what it promises on simulated ones.
 */
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "capture/calibrate.h"
#include "capture/recording.h"
#include "drift/drift_estimator.h"
#include "fit/fit.h"
#include "fit/gravity.h"

namespace accel {
namespace {

constexpr double kMg = kMilliG;

std::string dataPath(const std::string& name) {
    return std::string(ACCELCAL_REAL_DATA) + "/" + name;
}

std::string readAll(const std::string& path) {
    std::ifstream in(path);
    // The recordings live outside the source tree; without them this suite
    // has tested nothing, so it fails (never skips) and says where it looked.
    if (!in)
        ADD_FAILURE() << "cannot read " << path
                      << ": the real-data suite needs the recordings (meson -Dreal-data-dir=DIR)";
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

/*
 * tomisuarez2 recorded at the Universidad Nacional de Cuyo, Mendoza
 * (32.89 S, ~750 m).  Their own fit assumed 9.80665, but nothing in the data
 * fixes g (the sensor's scale is unknown to +-3 %), so the local normal
 * gravity is used; the figures below are ratios to g and barely depend on it.
 */
double mendozaGravity() {
    return normalGravity(-32.89, 750);
}

Vec3 meanCounts(const RawPose& pose) {
    Vec3 mean = Vec3::Zero();
    for (const auto& c : pose.counts)
        mean += Vec3(c[0], c[1], c[2]);
    return mean / static_cast<double>(pose.counts.size());
}

CalibrationReport calibrateTenPoses() {
    const auto capture =
        loadCaptureFile(dataPath("mpu6050_tomisuarez2/example_data_calibration.csv"));
    // A helper cannot ASSERT; an exception ends the test with the reason
    // (gtest reports it) instead of going on with nothing.
    if (!capture)
        throw std::runtime_error(capture.error().message);
    CalibrateOptions options;
    options.gravity.value = mendozaGravity();
    auto report = calibrate(*capture, options);
    if (!report)
        throw std::runtime_error(failureToJson(report.error()).dump());
    return *report;
}

TEST(RealRecordings, RealMpu6050TenPosesFitWithSmallLeaveOneOutError) {
    const auto capture =
        loadCaptureFile(dataPath("mpu6050_tomisuarez2/example_data_calibration.csv"));
    ASSERT_TRUE(capture) << capture.error().message;
    EXPECT_TRUE(capture->fromRecording);
    EXPECT_DOUBLE_EQ(capture->rateHz, 100);
    // One long Z-up start, five near-axis and four tilted positions.
    ASSERT_EQ(capture->poses.size(), 10u);

    const CalibrationReport report = calibrateTenPoses();
    EXPECT_EQ(report.poses.size(), 10u);
    ASSERT_TRUE(report.fit.leaveOneOutRms);
    EXPECT_LE(*report.fit.leaveOneOutRms, 0.6 * kMg);
    EXPECT_LE(*report.fit.leaveOneOutMax, 1.0 * kMg);
    // Its tilts miss the x-y plane: the design is usable but weak, and says so.
    EXPECT_GT(report.designConditioning, 50);
    EXPECT_TRUE(isSymmetricPositiveDefinite(report.fit.model.S));
    RecordProperty("loo_rms_mg", std::to_string(*report.fit.leaveOneOutRms / kMg));
    RecordProperty("loo_max_mg", std::to_string(*report.fit.leaveOneOutMax / kMg));
    ASSERT_TRUE(report.fit.leaveOneOutExpectedRms);
    RecordProperty("loo_expected_rms_mg", std::to_string(*report.fit.leaveOneOutExpectedRms / kMg));
    RecordProperty("residual_rms_mg", std::to_string(report.fit.residualRms / kMg));
    RecordProperty("conditioning", std::to_string(report.designConditioning));
}

TEST(RealRecordings, RealMpu6050CalibrationHoldsOnLaterCaptures) {
    const CalibrationReport report = calibrateTenPoses();
    double worst = 0;
    double squares = 0;
    size_t count = 0;
    for (const char* name : {"imu_static_test.csv", "imu_90_x_rot.csv"}) {
        const auto capture = loadCaptureFile(dataPath(std::string("mpu6050_tomisuarez2/") + name));
        ASSERT_TRUE(capture) << capture.error().message;
        ASSERT_FALSE(capture->poses.empty()) << name;
        for (const RawPose& pose : capture->poses) {
            const Vec3 corrected = report.fit.model.correct(meanCounts(pose) * capture->scale);
            const double error = std::abs(corrected.norm() - report.gravity);
            EXPECT_LE(error, 2.0 * kMg) << name << " " << pose.label;
            worst = std::max(worst, error);
            squares += error * error;
            ++count;
        }
    }
    const double rms = std::sqrt(squares / static_cast<double>(count));
    RecordProperty("held_out_worst_mg", std::to_string(worst / kMg));
    RecordProperty("held_out_rms_mg", std::to_string(rms / kMg));
    /*
     * The design is weak (no tilt in the x-y plane), and the error away from
     * the poses is ten times what predicting each pose from the others
     * shows.  The leave-one-out estimate referred to new orientations
     * (fit/leave_one_out.h) sees that from the leverages; the figure at the
     * poses does not.
     */
    ASSERT_TRUE(report.fit.leaveOneOutRms && report.fit.leaveOneOutExpectedRms);
    EXPECT_LT(*report.fit.leaveOneOutRms, rms / 3);
    EXPECT_NEAR(*report.fit.leaveOneOutExpectedRms, rms, 0.3 * rms);
    // The "90 degree" capture holds two orientations about a right angle apart
    // (turned by hand: 100 degrees).
    const auto rotated = loadCaptureFile(dataPath("mpu6050_tomisuarez2/imu_90_x_rot.csv"));
    ASSERT_EQ(rotated->poses.size(), 2u);
    const Vec3 a = meanCounts(rotated->poses[0]), b = meanCounts(rotated->poses[1]);
    EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())) * 180 / M_PI, 90, 15);
}

/*
 * The drift watch on the same later captures, streamed as the daemon would
 * stream them (every sample, corrected by the ten-pose calibration, with
 * the recording's clock): it finds the rests itself and must tell what the
 * pose-by-pose score above says, about 1.6 mg RMS, above its 1 mg bound.
 * The static capture rests where the rotated one starts: two orientations,
 * one short of the evidence an advice needs, so none is given.
 */
TEST(RealRecordings, RealMpu6050LaterCapturesScoredByTheDriftWatch) {
    const CalibrationReport report = calibrateTenPoses();
    DriftOptions options;
    options.gravity = report.gravity;
    DriftEstimator watch(options);
    unsigned advices = 0;
    int64_t startNs = 0;
    uint64_t seq = 0;
    double squares = 0;
    size_t poses = 0;
    for (const char* name : {"imu_static_test.csv", "imu_90_x_rot.csv"}) {
        const std::string path = dataPath(std::string("mpu6050_tomisuarez2/") + name);
        const auto recording = parseRecording(readAll(path));
        ASSERT_TRUE(recording) << recording.error().message;
        ASSERT_GT(recording->rateHz, 0);
        for (size_t i = 0; i < recording->counts.size(); ++i) {
            Reading reading;
            reading.seq = seq++;
            reading.timestampNs =
                startNs + static_cast<int64_t>(std::llround(double(i) * 1e9 / recording->rateHz));
            const auto& c = recording->counts[i];
            const Vec3 v = Vec3(c[0], c[1], c[2]) * report.scale;
            const Vec3 a = report.fit.model.correct(v);
            reading.raw = {v.x(), v.y(), v.z()};
            reading.corrected = {a.x(), a.y(), a.z()};
            if (watch.add(reading) == DriftEstimator::Event::Advised)
                ++advices;
        }
        if (watch.flush() == DriftEstimator::Event::Advised)
            ++advices;
        startNs += 3'600'000'000'000; // the next capture, an hour later
        // The pose-by-pose score of the same captures, for comparison.
        const auto capture = loadCaptureFile(path);
        ASSERT_TRUE(capture) << capture.error().message;
        for (const RawPose& pose : capture->poses) {
            const double error =
                report.fit.model.correct(meanCounts(pose) * capture->scale).norm() - report.gravity;
            squares += error * error;
            ++poses;
        }
    }
    const double poseRmsMg = std::sqrt(squares / static_cast<double>(poses)) / kMg;
    const DriftEstimate& estimate = watch.estimate();
    RecordProperty("drift_rms_mg", std::to_string(estimate.rmsMg));
    RecordProperty("pose_rms_mg", std::to_string(poseRmsMg));
    RecordProperty("still_periods", std::to_string(estimate.stillPeriods));
    RecordProperty("orientations", std::to_string(estimate.orientations));
    EXPECT_EQ(estimate.orientations, 2u);
    EXPECT_GE(estimate.stillPeriods, 3u);
    EXPECT_NEAR(estimate.rmsMg, poseRmsMg, 0.25 * poseRmsMg);
    EXPECT_GT(estimate.rmsMg, options.boundMg);
    EXPECT_EQ(advices, 0u);
    EXPECT_FALSE(watch.advised());
}

/*
 * imu_tk's published run on its Xsens recording: threshold x6 over the
 * first 50 s, a 101-sample window, 38 intervals, the first 100 samples of
 * each fitted with residual g - |T K (raw - b)|, final Ceres cost
 * (half the sum of squares) 0.120131.  A symmetric S is the same family:
 * |T K v| = |S v| when S^T S = (T K)^T (T K).
 */
TEST(RealRecordings, RealXsensReproducesImuTkCost) {
    const auto recording = parseRecording(readAll(dataPath("imu_tk_xsens/xsens_acc.mat")));
    ASSERT_TRUE(recording) << recording.error().message;
    EXPECT_NEAR(recording->rateHz, 100, 0.5);

    IntervalOptions options;
    options.initStaticSeconds = 50;
    options.windowSeconds = 101 / 100.0;
    options.thresholdMultiplier = 6;
    options.minIntervalSeconds = 1.0;
    const auto intervals = findStillIntervals(recording->counts, 100, options);
    ASSERT_EQ(intervals.size(), 38u);

    // Counts are unsigned around 32768; a nominal scale keeps V near m/s^2.
    constexpr double kOrigin = 32768;
    constexpr double kScale = 0.00242;
    constexpr double kGravity = 9.81744;
    std::vector<Vec3> samples;
    for (const SampleRange& range : intervals)
        for (size_t i = range.begin; i < range.begin + 100; ++i)
            samples.push_back(
                (Vec3(recording->counts[i][0], recording->counts[i][1], recording->counts[i][2]) -
                 Vec3::Constant(kOrigin)) *
                kScale);
    FitOptions fitOptions;
    fitOptions.gravity = kGravity;
    fitOptions.leaveOneOut = false;
    const auto fit = fitCalibration(samples, fitOptions);
    ASSERT_TRUE(fit) << fit.error().message;

    double cost = 0;
    for (const Vec3& v : samples) {
        const double r = kGravity - fit->model.correct(v).norm();
        cost += 0.5 * r * r;
    }
    EXPECT_NEAR(cost, 0.120131, 0.120131 * 2e-3);
    RecordProperty("cost", std::to_string(cost));

    Mat3 t;
    t << 1, -0.0033593, -0.00890639, 0, 1, -0.0213341, 0, 0, 1;
    const Mat3 tk = t * Vec3(0.00241278, 0.00242712, 0.00241168).asDiagonal();
    const Mat3 sCounts = fit->model.S * kScale; // per count
    const Mat3 ours = sCounts.transpose() * sCounts;
    const Mat3 theirs = tk.transpose() * tk;
    EXPECT_LT((ours - theirs).norm() / theirs.norm(), 2e-4);
    RecordProperty("metric_difference", std::to_string((ours - theirs).norm() / theirs.norm()));
    const Vec3 bias = fit->model.O / kScale + Vec3::Constant(kOrigin);
    EXPECT_LT((bias - Vec3(33124.2, 33275.2, 32364.4)).cwiseAbs().maxCoeff(), 1.0);
}

/*
 * CK-Explorer's acc_log.csv: 160 consecutive static poses of exactly 100
 * samples each, in g (multiples of 1/16384), about half of them repeating an
 * earlier orientation within a few degrees.  Issue 13: this capture ended in
 * "88 of 160 poses rejected".  The pose boundaries are implicit, every 100
 * rows (ORIGIN.md), so the poses are cut here.
 */
Capture ckExplorerCapture() {
    const auto recording =
        parseRecording("Fs,100\n" + readAll(dataPath("ck_explorer_acclog/acc_log.csv")));
    if (!recording)
        throw std::runtime_error(recording.error().message);
    Capture capture;
    capture.units = CaptureUnits::G;
    capture.scale = kStandardGravity;
    capture.rateHz = 100;
    for (size_t begin = 0; begin + 100 <= recording->counts.size(); begin += 100) {
        RawPose pose;
        pose.label = fmt::format("rows {}-{}", begin + 2, begin + 101);
        pose.counts.assign(recording->counts.begin() + static_cast<std::ptrdiff_t>(begin),
                           recording->counts.begin() + static_cast<std::ptrdiff_t>(begin + 100));
        capture.poses.push_back(std::move(pose));
    }
    return capture;
}

TEST(RealRecordings, RealCkExplorerWithRepeatsIsFitted) {
    const Capture capture = ckExplorerCapture();
    ASSERT_EQ(capture.poses.size(), 160u);
    CalibrateOptions options;
    options.gravity.value = kStandardGravity; // values in g: only ratios to g matter
    const auto report = calibrate(capture, options);
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->poses.size() + report->rejections.size(), 160u);
    EXPECT_EQ(report->distinct + report->repeats, report->poses.size());
    EXPECT_GE(report->repeats, 80u);
    ASSERT_TRUE(report->fit.leaveOneOutRms && report->repeatSpread);
    EXPECT_LT(report->fit.residualRms, 1.5 * kMg);
    EXPECT_LT(*report->fit.leaveOneOutRms, 2.0 * kMg);
    RecordProperty("poses", std::to_string(report->poses.size()));
    RecordProperty("distinct", std::to_string(report->distinct));
    RecordProperty("repeats", std::to_string(report->repeats));
    RecordProperty("residual_rms_mg", std::to_string(report->fit.residualRms / kMg));
    RecordProperty("loo_rms_mg", std::to_string(*report->fit.leaveOneOutRms / kMg));
    RecordProperty("loo_expected_rms_mg",
                   std::to_string(report->fit.leaveOneOutExpectedRms.value_or(-1) / kMg));
    RecordProperty("repeat_spread_mg", std::to_string(*report->repeatSpread / kMg));
    std::printf("ck_explorer: %zu poses, %zu distinct, %zu repeats, %zu rejected; residual %.3f "
                "mg, loo %.3f mg (expected %.3f), repeat spread %.3f mg\n",
                report->poses.size(), report->distinct, report->repeats, report->rejections.size(),
                report->fit.residualRms / kMg, *report->fit.leaveOneOutRms / kMg,
                report->fit.leaveOneOutExpectedRms.value_or(-1) / kMg, *report->repeatSpread / kMg);
}

// The distinct poses alone predict the repeats they never saw, and their
// leave-one-out figure says so beforehand.
TEST(RealRecordings, RealCkExplorerDistinctPosesPredictTheRepeats) {
    const Capture all = ckExplorerCapture();
    CalibrateOptions options;
    options.gravity.value = kStandardGravity;
    const auto full = calibrate(all, options);
    ASSERT_TRUE(full);
    Capture distinct = all;
    distinct.poses.clear();
    std::vector<Vec3> heldOut;
    for (const PoseSummary& pose : full->poses) {
        if (pose.repeatOf == 0)
            distinct.poses.push_back(all.poses[pose.pose - 1]);
        else
            heldOut.push_back(pose.meanCounts * full->scale);
    }
    const auto report = calibrate(distinct, options);
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->repeats, 0u);
    double squares = 0;
    for (const Vec3& v : heldOut) {
        const double e = report->fit.model.correct(v).norm() - kStandardGravity;
        squares += e * e;
    }
    const double rms = std::sqrt(squares / static_cast<double>(heldOut.size()));
    ASSERT_TRUE(report->fit.leaveOneOutRms);
    EXPECT_LT(rms, 2.0 * kMg);
    EXPECT_NEAR(*report->fit.leaveOneOutRms, rms, 0.5 * rms);
    RecordProperty("held_out_rms_mg", std::to_string(rms / kMg));
    std::printf("ck_explorer distinct: %zu poses fitted, %zu held out: %.3f mg RMS; loo %.3f mg "
                "(expected %.3f)\n",
                report->poses.size(), heldOut.size(), rms / kMg, *report->fit.leaveOneOutRms / kMg,
                report->fit.leaveOneOutExpectedRms.value_or(-1) / kMg);
}

} // namespace
} // namespace accel
