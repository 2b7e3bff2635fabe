// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

/*
 * Reading a started SampleSource the way the daemon's loop does (poll its
 * fd, then read), for the tests of the libiio sources.
 */
#include <array>
#include <optional>
#include <span>
#include <vector>

#include <poll.h>
#include <time.h>

#include "base/result.h"
#include "sensor/sample_source.h"

namespace accel::test {

inline int64_t monoNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Reads until `count` samples arrived, the deadline passed, or read() failed.
struct Capture {
    std::vector<Sample> samples;
    std::optional<Error> error;
    size_t wakeups = 0; // times fd() was readable
};

inline Capture readSamples(SampleSource& source, size_t count, double timeoutS) {
    Capture c;
    std::vector<Sample> chunk(64);
    int64_t deadline = monoNs() + int64_t(timeoutS * 1e9);
    while (c.samples.size() < count) {
        int64_t left = (deadline - monoNs()) / 1'000'000;
        if (left <= 0)
            break;
        pollfd p{source.fd(), POLLIN, 0};
        if (poll(&p, 1, int(left)) <= 0)
            continue;
        ++c.wakeups;
        Result<size_t> n = source.read(
            std::span<Sample>(chunk).first(std::min(chunk.size(), count - c.samples.size())));
        if (!n) {
            c.error = n.error();
            break;
        }
        c.samples.insert(c.samples.end(), chunk.begin(), chunk.begin() + long(*n));
    }
    return c;
}

inline std::array<double, 3> meanCounts(std::span<const Sample> s) {
    std::array<double, 3> m{};
    for (const Sample& x : s)
        for (size_t i = 0; i < 3; ++i)
            m[i] += x.counts[i];
    for (double& v : m)
        v /= double(s.size());
    return m;
}

} // namespace accel::test
