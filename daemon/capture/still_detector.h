// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace accel {

using RawSamples = std::span<const std::array<double, 3>>;

// A half-open range [begin, end) of sample indices.
struct SampleRange {
    size_t begin = 0;
    size_t end = 0;

    size_t size() const { return end - begin; }
};

/*
 * Finding the still part of one pose.  The samples are cut into windows of
 * `windowSeconds`; a window is quiet when every axis's standard deviation
 * is at most `maxStd` (m/s^2).  Consecutive quiet windows whose means stay
 * within `maxDrift` (m/s^2) of the run's first window form a still run (a
 * slow slide of the board breaks it).  The longest run is the still window;
 * what comes before it (the hand letting go) is dropped.
 */
struct StillOptions {
    double windowSeconds = 0.5;
    double maxStd = 0.08;   // m/s^2, ~8 mg: MPU6050 noise is ~2.5 mg RMS at 21 Hz DLPF
    double maxDrift = 0.15; // m/s^2, ~0.9 degrees of tilt
    double minStillSeconds = 1.0;
};

// The still window of a pose, or nullopt when it is never still for
// minStillSeconds.  `scale` converts counts to m/s^2.
std::optional<SampleRange> findStillWindow(RawSamples counts, double rateHz, double scale,
                                           const StillOptions& options);

/*
 * Still intervals of a continuous recording, as imu_tk does it: the
 * variance of each axis over a sliding window of `windowSeconds` (centred),
 * its norm compared against `thresholdMultiplier` times the same norm over
 * the initial static period of `initStaticSeconds`; runs of static samples
 * at least `minIntervalSeconds` long are the intervals.
 */
struct IntervalOptions {
    double initStaticSeconds = 30.0;
    double windowSeconds = 1.0;
    double thresholdMultiplier = 2.0;
    double minIntervalSeconds = 1.0;
    // Samples dropped at each end of an interval (the transition in and out).
    double trimSeconds = 0.0;
};

std::vector<SampleRange> findStillIntervals(RawSamples counts, double rateHz,
                                            const IntervalOptions& options);

} // namespace accel
