// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * CPU time per sample from the libiio buffer to a corrected sample in
 * memory, at 1 kHz: refill from /dev/iio:device0, decode with the scan
 * formats, convert with the scale and apply A = S (V - O).  Runs under
 * emulated-mpu6050 --rate 1000 (the simulator's CPU is another process and
 * not counted); waiting in poll() costs no CPU and is not counted either.
 */
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <vector>

#include <benchmark/benchmark.h>
#include <poll.h>

#include "fit/model.h"
#include "sensor/correction.h"
#include "sensor/sample_source.h"

namespace accel {
namespace {

double clockSeconds(clockid_t clock) {
    timespec ts{};
    clock_gettime(clock, &ts);
    return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

void bufferToCorrectedSample(benchmark::State& state) {
    Result<std::unique_ptr<SampleSource>> source = openIioSource({});
    if (!source) {
        state.SkipWithError(source.error().message.c_str());
        return;
    }
    if (Result<void> r = (*source)->start(1000); !r) {
        state.SkipWithError(r.error().message.c_str());
        return;
    }
    SampleSource& src = **source;
    const double scale = src.info().scale;
    CalibrationModel model;
    model.S << 1.01, 0.004, -0.002, 0.004, 0.99, 0.001, -0.002, 0.001, 1.02;
    model.O << 0.1, -0.2, 0.3;

    std::vector<Sample> samples(256);
    const Correction correction{scale, model};
    std::vector<Reading> corrected(samples.size());
    uint64_t total = 0;
    double cpu = 0;
    const double wall0 = clockSeconds(CLOCK_MONOTONIC);
    for (auto _ : state) {
        pollfd p{src.fd(), POLLIN, 0};
        if (poll(&p, 1, 2000) <= 0) {
            state.SkipWithError("no data from the sensor within 2 s");
            break;
        }
        const double cpu0 = clockSeconds(CLOCK_PROCESS_CPUTIME_ID);
        Result<size_t> n = src.read(samples);
        if (!n) {
            state.SkipWithError(n.error().message.c_str());
            break;
        }
        for (size_t i = 0; i < *n; ++i)
            corrected[i] = correction.apply(samples[i], total + i);
        benchmark::DoNotOptimize(corrected.data());
        cpu += clockSeconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
        total += *n;
    }
    const double wall = clockSeconds(CLOCK_MONOTONIC) - wall0;
    SourceStats st = src.stats();
    state.counters["samples"] = double(total);
    state.counters["cpu_ns_per_sample"] = total ? cpu * 1e9 / double(total) : 0;
    state.counters["rate_hz"] = total / wall;
    state.counters["samples_per_wakeup"] = double(total) / double(state.iterations());
    state.counters["lost"] = double(st.lostSamples + st.overruns);
    src.stop();
}

BENCHMARK(bufferToCorrectedSample)->Unit(benchmark::kMicrosecond)->Iterations(250);

} // namespace
} // namespace accel

BENCHMARK_MAIN();
