// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The drift watch's cost per reading, the daemon's hot path: one minute of
 * a 1 kHz stream (the board resting, then moved between rests) through
 * DriftEstimator::add(), and the same readings with a gyro through
 * GyroBiasEstimator::add().  Figures in docs/benchmarks.md.
 */
#include <string>
#include <utility>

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

// The minute through a fresh estimator each iteration: `make()` makes one,
// `add(estimator, reading)` feeds it a reading.
template <typename Make, typename Add>
void runEstimator(benchmark::State& state, const std::vector<Reading>& readings, Make make,
                  Add add) {
    for (auto _ : state) {
        auto estimator = make();
        for (const Reading& reading : readings)
            benchmark::DoNotOptimize(add(estimator, reading));
        benchmark::DoNotOptimize(estimator.estimate());
    }
    state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(readings.size()));
}

void runWatch(benchmark::State& state, bool moving) {
    runEstimator(
        state, minuteAt1kHz(moving), [] { return DriftEstimator(DriftOptions{}); },
        [](DriftEstimator& watch, const Reading& reading) { return watch.add(reading); });
}

void runGyroBias(benchmark::State& state, bool moving) {
    std::vector<Reading> readings = minuteAt1kHz(moving);
    for (Reading& reading : readings)
        reading.gyro = std::array<double, 3>{0.03, -0.05, 0.014};
    const std::array<double, 3> applied{};
    runEstimator(
        state, readings, [] { return GyroBiasEstimator(); },
        [&](GyroBiasEstimator& estimator, const Reading& reading) {
            return estimator.add(reading, applied);
        });
}

// BM_DriftWatchResting1kHz, BM_DriftWatchMoved1kHz, BM_GyroBiasResting1kHz,
// BM_GyroBiasMoved1kHz: each estimator over the board resting, then moved.
[[maybe_unused]] const bool kRegistered = [] {
    using Run = void (*)(benchmark::State&, bool);
    const std::pair<const char*, Run> estimators[] = {{"BM_DriftWatch", runWatch},
                                                      {"BM_GyroBias", runGyroBias}};
    for (const std::pair<const char*, Run>& estimator : estimators)
        for (const bool moving : {false, true}) {
            const std::string name =
                std::string(estimator.first) + (moving ? "Moved1kHz" : "Resting1kHz");
            const Run run = estimator.second;
            benchmark::RegisterBenchmark(name.c_str(), [run, moving](benchmark::State& state) {
                run(state, moving);
            })->Unit(benchmark::kMillisecond);
        }
    return true;
}();

} // namespace
} // namespace accel

BENCHMARK_MAIN();
