// SPDX-License-Identifier: LGPL-2.1-or-later
#include "drift/drift_estimator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "fit/gravity.h"

namespace accel {

double spanSeconds(int64_t firstNs, int64_t lastNs, double count) {
    if (count < 2)
        return 0;
    return static_cast<double>(lastNs - firstNs) / 1e9 * count / (count - 1);
}

bool isGap(int64_t previousNs, int64_t ns, double maxGapSeconds) {
    const int64_t step = ns - previousNs;
    return step <= 0 || static_cast<double>(step) > maxGapSeconds * 1e9;
}

void DriftCluster::keep(const DriftRest& rest) {
    rests[next] = rest;
    next = (next + 1) % kRests;
    kept = std::min(kept + 1, kRests);
}

DriftRest DriftCluster::typical() const {
    if (kept == 1)
        return rests[(next + kRests - 1) % kRests];
    if (kept == 2) {
        const DriftRest& a = rests[(next + kRests - 1) % kRests];
        const DriftRest& b = rests[(next + kRests - 2) % kRests];
        DriftRest mean = a;
        mean.errorMg = (a.errorMg + b.errorMg) / 2;
        for (int i = 0; i < 3; ++i)
            mean.raw[i] = (a.raw[i] + b.raw[i]) / 2;
        mean.samples = a.samples + b.samples;
        mean.firstNs = std::min(a.firstNs, b.firstNs);
        mean.lastNs = std::max(a.lastNs, b.lastNs);
        return mean;
    }
    std::array<size_t, kRests> order = {0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](size_t i, size_t j) { return rests[i].errorMg < rests[j].errorMg; });
    return rests[order[1]];
}

int64_t DriftCluster::oldestNs() const {
    int64_t oldest = rests[(next + kRests - 1) % kRests].firstNs;
    for (size_t i = 0; i < kept; ++i)
        oldest = std::min(oldest, rests[(next + kRests - 1 - i) % kRests].firstNs);
    return oldest;
}

void DriftEstimator::Sums::add(const Reading& reading) {
    note(reading.timestampNs);
    for (int a = 0; a < 3; ++a) {
        corrected[a] += reading.corrected[a];
        raw[a] += reading.raw[a];
    }
}

void DriftEstimator::Sums::add(const Sums& other) {
    appendRun(*this, other, [](Sums& run, const Sums& later) {
        for (int a = 0; a < 3; ++a) {
            run.corrected[a] += later.corrected[a];
            run.raw[a] += later.raw[a];
        }
    });
}

DriftEstimator::DriftEstimator(const DriftOptions& options)
    : options_(options), detector_(options.still) {
}

void DriftEstimator::reset() {
    *this = DriftEstimator(options_);
}

DriftEstimator::Event DriftEstimator::add(const Reading& reading) {
    Event event = Event::None;
    if (lastNs_ && isGap(*lastNs_, reading.timestampNs, options_.maxGapSeconds))
        event = flush();
    lastNs_ = reading.timestampNs;

    const bool wasStill = detector_.still();
    const StillDetector::Verdict verdict = detector_.add(reading.timestampNs, reading.corrected);
    if (verdict != StillDetector::Verdict::Pending) {
        // window_ holds the window just judged; this reading begins the next.
        if (verdict == StillDetector::Verdict::Still) {
            if (!wasStill)
                segment_ = {};
            segment_.add(window_);
            if (spanSeconds(segment_.firstNs, segment_.lastNs, segment_.count) >=
                options_.maxPeriodSeconds)
                event = std::max(event, closePeriod());
        } else {
            // Motion, or the board settled elsewhere (a new run from this window).
            if (wasStill)
                event = std::max(event, closePeriod());
            segment_ = {};
            if (detector_.still())
                segment_ = window_;
        }
        window_ = {};
    }
    window_.add(reading);
    return event;
}

DriftEstimator::Event DriftEstimator::flush() {
    const Event event = detector_.still() ? closePeriod() : Event::None;
    detector_.reset();
    window_ = {};
    segment_ = {};
    lastNs_.reset();
    return event;
}

DriftEstimator::Event DriftEstimator::closePeriod() {
    const Sums period = segment_;
    segment_ = {};
    if (period.count < 3 ||
        spanSeconds(period.firstNs, period.lastNs, period.count) < options_.minPeriodSeconds)
        return Event::None;
    return usePeriod(period);
}

DriftEstimator::Event DriftEstimator::usePeriod(const Sums& period) {
    std::array<double, 3> mean;
    for (int a = 0; a < 3; ++a)
        mean[a] = period.corrected[a] / period.count;
    const double norm = std::hypot(mean[0], mean[1], mean[2]);
    const double errorMg = (norm - options_.gravity) / kMilliG;
    if (!std::isfinite(errorMg) || norm <= 0)
        return Event::None;
    if (std::abs(errorMg) > options_.outlierMg) {
        ++estimate_.outliers;
        return Event::None;
    }

    const std::array<double, 3> direction = {mean[0] / norm, mean[1] / norm, mean[2] / norm};
    DriftCluster& cluster = clusterFor(direction);
    DriftRest rest;
    rest.errorMg = errorMg;
    for (int a = 0; a < 3; ++a)
        rest.raw[a] = period.raw[a] / period.count;
    rest.samples = period.count;
    rest.firstNs = period.firstNs;
    rest.lastNs = period.lastNs;
    cluster.keep(rest);
    ++estimate_.periodsSeen;
    ++cluster.periods;
    cluster.lastPeriod = estimate_.periodsSeen;

    updateEstimate();
    if (!advised_ && estimate_.orientations >= options_.minOrientations &&
        estimate_.rmsMg > options_.boundMg) {
        // Once per calibration: a sensor that warms and cools every day
        // would otherwise say it every day.
        advised_ = true;
        advisedAt_ = estimate_;
        return Event::Advised;
    }
    return Event::Updated;
}

DriftCluster& DriftEstimator::clusterFor(const std::array<double, 3>& direction) {
    const double cosLimit = std::cos(options_.clusterAngleDeg * std::numbers::pi / 180.0);
    DriftCluster* nearest = nullptr;
    double nearestCos = -2;
    for (DriftCluster& cluster : clusters_) {
        if (!cluster.used)
            continue;
        const double c = cluster.direction[0] * direction[0] + cluster.direction[1] * direction[1] +
                         cluster.direction[2] * direction[2];
        if (c > nearestCos) {
            nearest = &cluster;
            nearestCos = c;
        }
    }
    if (nearest && nearestCos >= cosLimit)
        return *nearest;

    // A new orientation: a free slot, or the one seen least recently.
    DriftCluster* slot = &clusters_[0];
    for (DriftCluster& cluster : clusters_) {
        if (!cluster.used) {
            slot = &cluster;
            break;
        }
        if (cluster.lastPeriod < slot->lastPeriod)
            slot = &cluster;
    }
    *slot = DriftCluster{};
    slot->used = true;
    slot->direction = direction;
    return *slot;
}

void DriftEstimator::updateEstimate() {
    double squares = 0;
    unsigned orientations = 0;
    uint64_t periods = 0;
    int64_t since = 0;
    for (const DriftCluster& cluster : clusters_) {
        if (!cluster.used || cluster.kept == 0)
            continue;
        const double value = cluster.typical().errorMg;
        squares += value * value;
        periods += cluster.kept;
        since = orientations == 0 ? cluster.oldestNs() : std::min(since, cluster.oldestNs());
        ++orientations;
    }
    estimate_.orientations = orientations;
    estimate_.stillPeriods = periods;
    estimate_.sinceNs = since;
    estimate_.rmsMg = orientations > 0 ? std::sqrt(squares / orientations)
                                       : std::numeric_limits<double>::quiet_NaN();
}

std::string DriftEstimator::reason() const {
    if (!advised_)
        return {};
    return fmt::format("the calibration has drifted: |a| - g is {:.2f} mg RMS over {} "
                       "orientations ({} still periods), above the bound of {:.2f} mg",
                       advisedAt_.rmsMg, advisedAt_.orientations, advisedAt_.stillPeriods,
                       options_.boundMg);
}

} // namespace accel
