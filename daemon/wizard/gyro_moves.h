// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "fit/model.h"

namespace accel {

/*
 * The gyro's readings of each move between two poses of the nine-pose run
 * (issue 24, item 4), kept for the gyro's scale and misalignment fit
 * (fit/gyro_fit.h), which integrates them from the end of one pose's still
 * window to the start of the next's, and edgeSeconds into each: a window
 * of the still detector is quiet with a sample or two of motion at its
 * edge (at 2 rad/s one 50 Hz sample is 0.39 m/s^2 away, and a 25-sample
 * window's spread is then 0.08, under its 0.15), and the turn those carry,
 * degrees, would be lost, where a still second's more gyro noise costs
 * hundredths of one.  The poses are consecutive in time,
 * whatever their numbers (any order, Capture(n)); a capture rejected
 * between them, or a capture given up, is only more of the same move (the
 * board rested or moved on between them, and the gyro saw it all).
 *
 * What a move may not have is a hole: a step between samples that is not
 * about one period (samples lost in a FIFO overflow, a clock step: the
 * wizard's time line replaces those by one period, which the integral
 * cannot), a sample without the gyro, or the gyro at its rails (turned
 * faster than its range).  Such a move is dropped, and said why.
 *
 * Bounded: samples are averaged in groups of at most 1/kFitRateHz (none at
 * the default 50 Hz, five at 1 kHz: the integral of a rate is linear in it,
 * so this changes the rotation only by how far the axis turns in 5 ms; and
 * the fit, which integrates every move some 19 times an iteration, stays
 * well within a D-Bus call on a board),
 * and a move longer than maxSeconds is dropped as it grows past the bound.
 * At most maxSeconds x kFitRateHz entries of 24 bytes per move: 576 KiB,
 * and the 17 moves of an 18-pose run 9.8 MiB, both only if every move took
 * two minutes; a minute's review costs nothing (only the last seconds are
 * kept while no move is open).
 */
// Into each pose's still window: the still detector's window (StillOptions).
inline constexpr double kGyroEdgeSeconds = 0.5;

struct GyroMoveLimits {
    double maxSeconds = 120;
    double edgeSeconds = kGyroEdgeSeconds;
};

// One move between two captured poses, in the gyro's counts.
struct RecordedGyroMove {
    unsigned fromPose = 0, toPose = 0; // the design's numbers when captured
    std::string fromLabel, toLabel;
    Vec3 accelBefore = Vec3::Zero(), accelAfter = Vec3::Zero(); // the poses' mean counts
    std::vector<Vec3> rates;                                    // gyro counts
    std::vector<double> dt;                                     // s, to the next entry
};

struct DroppedGyroMove {
    unsigned fromPose = 0, toPose = 0;
    std::string reason; // "the move from pose 3 (+X up) to pose 4 (-X up) ..."
};

class GyroMoveRecorder {
public:
    // At most this many entries a second are kept.
    static constexpr double kFitRateHz = 200;

    // A new run at `rateHz` (the device's; 0: unknown, no averaging).
    void start(double rateHz, const GyroMoveLimits& limits = {});
    void clear();

    /*
     * One sample, in time order: `rawNs` the driver's timestamp (holes are
     * judged on it), `timeNs` the wizard's time line (the poses' still
     * windows are on it), the gyro's counts if the sample has them.
     */
    void add(int64_t rawNs, int64_t timeNs, const std::optional<std::array<int16_t, 3>>& gyro);

    /*
     * A pose was captured, its still window [firstNs, lastNs] on the
     * wizard's time line: the move in progress ends at firstNs (plus the
     * edge), and the next begins at lastNs (less the edge).
     */
    void poseCaptured(unsigned pose, const std::string& label, const Vec3& accelMeanCounts,
                      int64_t firstNs, int64_t lastNs);

    const std::vector<RecordedGyroMove>& moves() const { return moves_; }
    const std::vector<DroppedGyroMove>& dropped() const { return dropped_; }
    // Entries held for the move in progress (for the bound's tests).
    size_t pending() const { return buffer_.size(); }

private:
    /*
     * A step longer than kHoleSteps typical steps has lost a sample at
     * least: halfway between none lost (1) and one (2), well clear of a
     * driver's timestamp jitter.  The typical step follows the steps that
     * are no hole over about kStepFollowSamples samples: a driver whose rate
     * is not what it says is learnt at once.  While no move is open the
     * newest kLeadNs are kept: a pose's still window ends up to a detector
     * window (0.5 s) before its capture completes, and the next move
     * starts there.
     */
    static constexpr double kHoleSteps = 1.5;
    static constexpr double kStepFollowSamples = 16;
    static constexpr int64_t kLeadNs = 3'000'000'000;

    enum Flag : uint8_t { kHoleBefore = 1, kSaturated = 2 };
    struct Entry {
        int64_t timeNs = 0;
        std::array<float, 3> counts{}; // the group's mean
        uint8_t flags = 0;
    };
    struct OpenMove {
        unsigned pose = 0;
        std::string label;
        Vec3 accel = Vec3::Zero();
        int64_t fromNs = 0;
        bool tooLong = false;
    };

    void flushGroup();
    void trim(int64_t nowNs);
    std::optional<std::string> closeMove(const OpenMove& open, int64_t toNs,
                                         RecordedGyroMove& move) const;

    GyroMoveLimits limits_;
    unsigned groupSize_ = 1;
    std::deque<Entry> buffer_;
    std::optional<OpenMove> open_;
    // The group being averaged.
    std::array<double, 3> groupSum_{};
    int64_t groupTimeSum_ = 0;
    unsigned groupCount_ = 0;
    uint8_t groupFlags_ = 0;
    // Hole detection on the driver's timestamps.
    std::optional<int64_t> lastRawNs_;
    double typicalStepNs_ = 0;
    std::vector<RecordedGyroMove> moves_;
    std::vector<DroppedGyroMove> dropped_;
};

} // namespace accel
