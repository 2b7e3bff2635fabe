// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The drift watch's cost per reading, the daemon's hot path: one minute of
 * a 1 kHz stream (the board resting, then moved between rests) through
 * DriftEstimator::add(), and the same readings with a gyro through
 * GyroBiasEstimator::add().  Figures in docs/benchmarks.md.
 */
#include <benchmark/benchmark.h>

#include "drift/drift_estimator.h"
#include "drift/gyro_bias_estimator.h"
#include "sensor/correction.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

std::vector<Reading> minuteAt1kHz(bool moving) {
    test::SensorOptions options;
    options.rateHz = 1000;
    test::SimulatedMpu6050 sensor(options);
    Correction correction;
    correction.scale = options.scale;
    correction.model = sensor.truth();
    std::vector<Sample> samples;
    Vec3 facing = Vec3::UnitZ();
    for (int i = 0; i < 10; ++i) {
        const Vec3 next = moving ? Vec3(i % 3 == 0, i % 3 == 1, i % 3 == 2) : facing;
        if (moving)
            for (const Sample& s : sensor.transition(facing, next, 1.0))
                samples.push_back(s);
        for (const Sample& s : sensor.pose(next, moving ? 5.0 : 6.0))
            samples.push_back(s);
        facing = next;
    }
    std::vector<Reading> readings;
    readings.reserve(samples.size());
    for (const Sample& s : samples)
        readings.push_back(correction.apply(s, readings.size()));
    return readings;
}

void runWatch(benchmark::State& state, bool moving) {
    const std::vector<Reading> readings = minuteAt1kHz(moving);
    for (auto _ : state) {
        DriftOptions options;
        DriftEstimator watch(options);
        for (const Reading& reading : readings)
            benchmark::DoNotOptimize(watch.add(reading));
        benchmark::DoNotOptimize(watch.estimate());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(readings.size()));
}

void BM_DriftWatchResting1kHz(benchmark::State& state) {
    runWatch(state, false);
}
BENCHMARK(BM_DriftWatchResting1kHz)->Unit(benchmark::kMillisecond);

void BM_DriftWatchMoved1kHz(benchmark::State& state) {
    runWatch(state, true);
}
BENCHMARK(BM_DriftWatchMoved1kHz)->Unit(benchmark::kMillisecond);

void runGyroBias(benchmark::State& state, bool moving) {
    std::vector<Reading> readings = minuteAt1kHz(moving);
    for (Reading& reading : readings)
        reading.gyro = std::array<double, 3>{0.03, -0.05, 0.014};
    const std::array<double, 3> applied{};
    for (auto _ : state) {
        GyroBiasEstimator estimator;
        for (const Reading& reading : readings)
            benchmark::DoNotOptimize(estimator.add(reading, applied));
        benchmark::DoNotOptimize(estimator.estimate());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(readings.size()));
}

void BM_GyroBiasResting1kHz(benchmark::State& state) {
    runGyroBias(state, false);
}
BENCHMARK(BM_GyroBiasResting1kHz)->Unit(benchmark::kMillisecond);

void BM_GyroBiasMoved1kHz(benchmark::State& state) {
    runGyroBias(state, true);
}
BENCHMARK(BM_GyroBiasMoved1kHz)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace accel

BENCHMARK_MAIN();
