// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "capture/still_detector.h"
#include "drift/reading_span.h"
#include "fit/gravity.h"
#include "sensor/reading.h"

namespace accel {

/*
 * The drift watch: how far a calibration has moved since it was made, seen
 * from the readings the daemon streams anyway.  Whenever the board rests
 * (the one still detector, capture/still_detector.h), |a| - g of that rest
 * is the error a user meets in that orientation; an offset that has moved
 * by d shows as about u . d in orientation u.  The estimate is the RMS of
 * |a| - g over the orientations seen, each orientation counted once however
 * long or often the board rests there, so that a board left on its desk for
 * a day does not outvote the other orientations.
 */
struct DriftOptions {
    // The screening's and the wizard's still detector, with their settings.
    StillOptions still;
    double gravity = kStandardGravity; // m/s^2: the calibration's local g
    // A rest shorter than this is not used (the hand may not have let go).
    double minPeriodSeconds = 2.0;
    // A long rest is cut into periods of this length, so that a board that
    // never moves still gives evidence, and recent evidence.
    double maxPeriodSeconds = 60.0;
    // Recalibration is advised when the estimate exceeds boundMg with at
    // least minOrientations orientations behind it.
    double boundMg = 1.0;
    unsigned minOrientations = 3;
    // Rests whose mean direction is within this angle share an orientation.
    double clusterAngleDeg = 20.0;
    // |a| - g beyond this is no rest on the ground (an elevator, a turning
    // car): more than the datasheet's whole zero-g change over 0-70 C.
    double outlierMg = 30.0;
    // No driver leaves a second between samples: a larger step, or one
    // backwards, is a gap (the stream stopped, the clock was set), and a
    // rest never spans one.
    double maxGapSeconds = 1.0;
};

// The length of a rest of `count` readings: n readings span n sample periods.
double spanSeconds(int64_t firstNs, int64_t lastNs, double count);
// A step of more than maxGapSeconds, or one backwards, is a gap in the
// stream (it stopped, the clock was set): a rest never spans one.
bool isGap(int64_t previousNs, int64_t ns, double maxGapSeconds);

// What the watch knows now.
struct DriftEstimate {
    double rmsMg = std::numeric_limits<double>::quiet_NaN(); // NaN until a rest is seen
    uint64_t stillPeriods = 0;                               // the rests the estimate rests on
    unsigned orientations = 0;                               // the orientations among them
    int64_t sinceNs = 0;      // start of the oldest of them (the readings' clock); 0: none
    uint64_t periodsSeen = 0; // every rest used since the last reset
    uint64_t outliers = 0;    // rests dropped as |a| - g beyond outlierMg

    bool known() const { return orientations > 0; }
};

// One rest: |a| - g, and the uncorrected mean V for the offset refinement.
struct DriftRest {
    double errorMg = 0;
    std::array<double, 3> raw{}; // mean V (counts x scale), m/s^2
    double samples = 0;
    int64_t firstNs = 0, lastNs = 0;
};

/*
 * One orientation's summary: fixed size, so that the watch's memory is
 * kClusters of these whatever the uptime.  It keeps the last kRests rests
 * there; its value is their median, so that one odd rest (a knock, a lift in
 * an elevator) moves nothing and a moved offset shows from its second rest
 * on.
 */
struct DriftCluster {
    static constexpr size_t kRests = 3;

    bool used = false;
    std::array<double, 3> direction{}; // unit, corrected frame: the first rest's
    uint64_t periods = 0;              // every rest here since the last reset
    // The number of the last rest seen here, counted over all orientations:
    // the least recent orientation is replaced (the readings' clock may be
    // set backwards, this count never is).
    uint64_t lastPeriod = 0;
    std::array<DriftRest, kRests> rests{}; // a ring, newest at rests[(next + kRests - 1) % kRests]
    size_t kept = 0, next = 0;

    void keep(const DriftRest& rest);
    // The median rest (the mean of two when only two are kept).
    DriftRest typical() const;
    int64_t oldestNs() const;
};

class DriftEstimator {
public:
    // A fixed number of orientations: the 6 faces, their 12 edges and a few
    // more; when all are used the least recently seen one is replaced.
    static constexpr size_t kClusters = 24;

    enum class Event {
        None,    // nothing new (the hot path: one reading)
        Updated, // a rest ended and the estimate changed
        Advised, // ... and it now exceeds the bound: advise recalibration (once)
    };

    explicit DriftEstimator(const DriftOptions& options = {});

    // One corrected reading.  No allocation: sums only.
    Event add(const Reading& reading);
    // The calibration changed: every rest was judged against the old one.
    void reset();
    // The stream stopped (device gone, buffer off): a rest in progress ends
    // here and is used when long enough.
    Event flush();

    // A new bound (a reload) keeps the evidence; it is judged at the next rest.
    void setBoundMg(double boundMg) { options_.boundMg = boundMg; }

    const DriftEstimate& estimate() const { return estimate_; }
    bool advised() const { return advised_; }
    // Why recalibration is advised, in a sentence with the figures of the
    // moment it was; empty when it is not.
    std::string reason() const;
    const DriftOptions& options() const { return options_; }
    const std::array<DriftCluster, kClusters>& clusters() const { return clusters_; }

private:
    struct Sums : ReadingSpan {
        std::array<double, 3> corrected{}, raw{};

        void add(const Reading& reading);
        void add(const Sums& other);
    };

    Event closePeriod();
    Event usePeriod(const Sums& period);
    DriftCluster& clusterFor(const std::array<double, 3>& direction);
    void updateEstimate();

    DriftOptions options_;
    StillDetector detector_;
    std::optional<int64_t> lastNs_;
    Sums window_;  // the detector's window in progress
    Sums segment_; // the rest in progress (whole windows of the still run)
    std::array<DriftCluster, kClusters> clusters_{};
    DriftEstimate estimate_;
    bool advised_ = false;
    DriftEstimate advisedAt_; // the estimate when the advice was given, for reason()
};

} // namespace accel
