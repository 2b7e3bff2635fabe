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

// Mean (m/s^2) and the largest per-axis standard deviation (m/s^2) of a
// stretch of samples: what "still" is judged on, here and in the wizard.
struct WindowStats {
    std::array<double, 3> mean{};
    double maxStd = 0;
};

WindowStats windowStats(RawSamples counts, double scale);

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
    // m/s^2, ~15 mg: MPU6050 noise is 2.5 mg RMS at the 21 Hz DLPF, up to
    // ~8 mg with the filter wide open; a hand letting go is far above.
    double maxStd = 0.15;
    double maxDrift = 0.15; // m/s^2, ~0.9 degrees of tilt
    double minStillSeconds = 1.0;
};

// The still window of a pose, or nullopt when it is never still for
// minStillSeconds.  `scale` converts counts to m/s^2.
std::optional<SampleRange> findStillWindow(RawSamples counts, double rateHz, double scale,
                                           const StillOptions& options);

/*
 * Still intervals of a continuous recording, as imu_tk does it: the
 * variance of each axis over a sliding window of `windowSeconds` (centred
 * on each sample), its norm compared against `thresholdMultiplier` times a
 * reference.  The reference is the same norm over the initial static
 * period of `initStaticSeconds` (imu_tk's convention: recordings start with
 * the sensor at rest); without one, the 10th percentile of the sliding
 * norms (the sensor's own noise, wherever it rests).  Runs of still samples
 * at least `minIntervalSeconds` long are the intervals.
 */
struct IntervalOptions {
    std::optional<double> initStaticSeconds;
    // Half a second: short enough that the hand's slow settling at either
    // end of a pose is cut off (on the real MPU6050 recording a 1 s window
    // keeps enough of it to triple the leave-one-out error).
    double windowSeconds = 0.5;
    // imu_tk tries 2-10 and keeps the cheapest fit; 6 finds every pose of
    // both real recordings in data/real without splitting any.
    double thresholdMultiplier = 6.0;
    double minIntervalSeconds = 1.0;
    // Samples dropped at each end of an interval (the transition in and out).
    double trimSeconds = 0.0;
};

std::vector<SampleRange> findStillIntervals(RawSamples counts, double rateHz,
                                            const IntervalOptions& options);

} // namespace accel
