// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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

/*
 * The one still detector, fed reading by reading: the offline screening
 * (findStillWindow), the wizard's live capture and calib-wizard's "hold
 * still" indicator all decide stillness here, with one StillOptions.
 *
 * Readings (m/s^2, with timestamps in ns) are cut into windows of
 * options.windowSeconds by time; a window is complete when a reading
 * arrives at least windowSeconds after the window's first.  A window is
 * quiet when it holds at least three readings and every axis's standard
 * deviation is at most maxStd.  Consecutive quiet windows whose means stay
 * within maxDrift of the run's first window form a still run; a slide of the
 * board to a new resting place starts a new run.  Readings are numbered from
 * 0 in the order added, so that a caller can keep the samples of the run
 * (runBegin()..runEnd()) without the detector storing any.
 */
class StillDetector {
public:
    enum class Verdict {
        Pending, // the window is still filling
        Still,   // the completed window extended the still run, or began the first
        Moved,   // the completed window broke the run (motion, or rest elsewhere)
    };

    StillDetector() = default;
    explicit StillDetector(const StillOptions& options);

    Verdict add(int64_t timestampNs, const std::array<double, 3>& reading);
    // At the end of the data: judges the window in progress if it spans a
    // whole window (the next reading would have completed it).
    Verdict finish();
    void reset();

    bool still() const { return runEnd_ > runBegin_; }
    // Length of the run: n readings span n sample periods.
    double stillSeconds() const;
    uint64_t runBegin() const { return runBegin_; }
    uint64_t runEnd() const { return runEnd_; }
    // First reading of the window in progress: the oldest one a caller that
    // keeps samples may still need (with runBegin() while still()).
    uint64_t windowBegin() const { return windowBegin_; }
    uint64_t readings() const { return count_; }
    const StillOptions& options() const { return options_; }

private:
    Verdict closeWindow();

    StillOptions options_;
    uint64_t count_ = 0;
    // The window in progress: sums of the readings less its first one.
    uint64_t windowBegin_ = 0;
    size_t windowSize_ = 0;
    int64_t windowFirstNs_ = 0, lastNs_ = 0, lastStepNs_ = 0;
    std::array<double, 3> windowOrigin_{}, sum_{}, squares_{};
    // The still run, and its first window's mean.
    uint64_t runBegin_ = 0, runEnd_ = 0;
    int64_t runFirstNs_ = 0, runLastNs_ = 0;
    std::array<double, 3> runMean_{};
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
    // end of a pose is cut off (a longer window keeps enough of it to spoil
    // the leave-one-out error: docs/calibration.md, "The limits, measured").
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
