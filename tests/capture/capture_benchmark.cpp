// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Screening + fit of a full nine-pose capture: 9 poses x 9000 raw samples
 * (the paper's three minutes per pose at 50 Hz), as calib-wizard fit and
 * the daemon's Fit() run it.  Target: <= 20 ms.
 */
#include <benchmark/benchmark.h>

#include "capture/calibrate.h"
#include "capture/recording.h"
#include "test_poses.h"

namespace accel {
namespace {

// A simulated capture of `poses` poses, 9000 samples each (180 s at 50 Hz).
void calibratePoses(benchmark::State& state, uint64_t seed, unsigned poses) {
    test::SimulatedMpu6050 sensor(test::SensorOptions::realistic(seed));
    const Capture capture = test::simulatedCapture(sensor, poses, 180.0, true);
    for (auto _ : state) {
        auto report = calibrate(capture, CalibrateOptions{});
        if (!report)
            state.SkipWithError(report.error().reason.c_str());
        benchmark::DoNotOptimize(report);
    }
    state.SetItemsProcessed(state.iterations() * int64_t(poses) * 9000);
}

void BM_CalibrateNinePoses9000Samples(benchmark::State& state) {
    calibratePoses(state, 3, 9);
}
BENCHMARK(BM_CalibrateNinePoses9000Samples)->Unit(benchmark::kMillisecond);

void BM_CalibrateEighteenPoses9000Samples(benchmark::State& state) {
    calibratePoses(state, 4, 18);
}
BENCHMARK(BM_CalibrateEighteenPoses9000Samples)->Unit(benchmark::kMillisecond);

// A continuous recording: parse 10,245 CSV rows, find the still intervals, fit.
void BM_CalibrateRealRecording(benchmark::State& state) {
    for (auto _ : state) {
        auto capture = loadCaptureFile(std::string(ACCELCAL_REAL_DATA) +
                                       "/mpu6050_tomisuarez2/example_data_calibration.csv");
        if (!capture) {
            state.SkipWithError(capture.error().message.c_str());
            break;
        }
        CalibrateOptions options;
        options.gravity.value = 9.7925;
        auto report = calibrate(*capture, options);
        benchmark::DoNotOptimize(report);
    }
}
BENCHMARK(BM_CalibrateRealRecording)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace accel

BENCHMARK_MAIN();
