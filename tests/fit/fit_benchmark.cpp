// SPDX-License-Identifier: LGPL-2.1-or-later
// The fit's cost: on nine pose means (the wizard's case) and on all raw
// samples of nine three-minute poses (9 x 9000).
#include <vector>

#include <benchmark/benchmark.h>

#include "fit/fit.h"
#include "support/pose_designs.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

std::vector<Vec3> rawReadings(unsigned poses, double seconds, std::vector<Vec3>* means) {
    test::SimulatedMpu6050 sensor(test::SensorOptions::realistic(1));
    const double scale = sensor.options().scale;
    std::vector<Vec3> readings;
    for (const Vec3& direction : test::nominalDesign(poses)) {
        const auto samples = sensor.pose(direction, seconds);
        for (const Sample& s : samples)
            readings.push_back(Vec3(s.counts[0], s.counts[1], s.counts[2]) * scale);
        if (means)
            means->push_back(test::meanReading(samples, scale));
    }
    return readings;
}

void fitOnPoseMeans(benchmark::State& state) {
    std::vector<Vec3> means;
    rawReadings(static_cast<unsigned>(state.range(0)), 180, &means);
    for (auto _ : state) {
        auto result = fitCalibration(means, FitOptions{});
        benchmark::DoNotOptimize(result);
    }
}
BENCHMARK(fitOnPoseMeans)->Arg(9)->Arg(12)->Arg(18)->Unit(benchmark::kMicrosecond);

void fitOnRawSamples(benchmark::State& state) {
    const std::vector<Vec3> readings = rawReadings(9, 180, nullptr);
    FitOptions options;
    options.leaveOneOut = false; // one refit per sample would be meaningless here
    for (auto _ : state) {
        auto result = fitCalibration(readings, options);
        benchmark::DoNotOptimize(result);
    }
    state.counters["samples"] = static_cast<double>(readings.size());
}
BENCHMARK(fitOnRawSamples)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace accel

BENCHMARK_MAIN();
