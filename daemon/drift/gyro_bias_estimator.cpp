// SPDX-License-Identifier: LGPL-2.1-or-later
#include "drift/gyro_bias_estimator.h"

#include <algorithm>
#include <cmath>

#include "drift/drift_estimator.h"

namespace accel {

namespace {

double medianOf(std::array<double, GyroBiasEstimator::kRests> values, size_t n) {
    std::sort(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n));
    return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

} // namespace

void GyroBiasEstimator::Sums::add(int64_t timestampNs, const std::array<double, 3>& gyro,
                                  double temperatureC) {
    if (count == 0)
        origin = gyro;
    note(timestampNs);
    for (int a = 0; a < 3; ++a) {
        // About the first reading: the spread is tiny next to the mean.
        const double d = gyro[a] - origin[a];
        sum[a] += d;
        squares[a] += d * d;
    }
    if (std::isfinite(temperatureC)) {
        temperatureSum += temperatureC;
        ++temperatures;
    }
}

void GyroBiasEstimator::Sums::add(const Sums& other) {
    appendRun(*this, other, [](Sums& run, const Sums& later) {
        // Onto run's origin; only the mean of a whole rest is used, not its
        // spread.
        for (int a = 0; a < 3; ++a)
            run.sum[a] += later.sum[a] + later.count * (later.origin[a] - run.origin[a]);
        run.temperatureSum += later.temperatureSum;
        run.temperatures += later.temperatures;
    });
}

std::array<double, 3> GyroBiasEstimator::Sums::mean() const {
    std::array<double, 3> m{};
    for (int a = 0; a < 3; ++a)
        m[a] = origin[a] + sum[a] / count;
    return m;
}

double GyroBiasEstimator::Sums::maxStd() const {
    double worst = 0;
    for (int a = 0; a < 3; ++a) {
        const double variance = (squares[a] - sum[a] * sum[a] / count) / std::max(1.0, count - 1);
        worst = std::max(worst, std::sqrt(std::max(0.0, variance)));
    }
    return worst;
}

GyroBiasEstimator::GyroBiasEstimator(const GyroBiasOptions& options)
    : options_(options), detector_(options.still) {
}

void GyroBiasEstimator::reset() {
    GyroBiasEstimator fresh(options_);
    fresh.thermal_ = thermal_;
    fresh.thermalReferenceC_ = thermalReferenceC_;
    *this = fresh;
}

bool GyroBiasEstimator::setThermal(const std::optional<ThermalDrift>& drift, double referenceC) {
    thermal_ = drift;
    thermalReferenceC_ = referenceC;
    if (kept_ == 0)
        return false;
    const GyroBiasEstimate before = estimate_;
    updateEstimate();
    return estimate_.bias != before.bias || estimate_.rests != before.rests;
}

std::array<double, 3> GyroBiasEstimator::referred(const GyroRest& rest) const {
    if (!thermal_)
        return rest.mean;
    const Vec3 change = thermal_->changeSince(thermalReferenceC_, rest.temperatureC);
    return {rest.mean[0] - change.x(), rest.mean[1] - change.y(), rest.mean[2] - change.z()};
}

bool GyroBiasEstimator::add(const Reading& reading, const std::array<double, 3>& applied) {
    if (!reading.gyro)
        return flush();
    bool changed =
        lastNs_ && isGap(*lastNs_, reading.timestampNs, options_.maxGapSeconds) && flush();
    lastNs_ = reading.timestampNs;

    const bool wasStill = detector_.still();
    const StillDetector::Verdict verdict = detector_.add(reading.timestampNs, reading.corrected);
    if (verdict != StillDetector::Verdict::Pending) {
        // window_ holds the window just judged; this reading begins the next.
        const bool quietGyro = window_.count >= 3 && quiet(window_);
        if (verdict == StillDetector::Verdict::Still && quietGyro && rest_.count > 0) {
            rest_.add(window_);
            if (spanSeconds(rest_.firstNs, rest_.lastNs, rest_.count) >= options_.maxRestSeconds)
                changed = closeRest() || changed;
        } else {
            // Motion, a gyro that is not quiet or has stepped, or the start
            // of a run.  A new rest may begin with this window: judged on its
            // own spread alone (rest_ is empty now).
            if (wasStill || rest_.count > 0)
                changed = closeRest() || changed;
            rest_ = {};
            if (detector_.still() && window_.count >= 3 && quiet(window_)) {
                rest_ = window_;
                restFirst_ = window_.mean();
            }
        }
        window_ = {};
    }
    std::array<double, 3> raw = *reading.gyro;
    for (int a = 0; a < 3; ++a)
        raw[a] += applied[a];
    window_.add(reading.timestampNs, raw, reading.temperatureC);
    return changed;
}

bool GyroBiasEstimator::quiet(const Sums& window) const {
    if (!(window.maxStd() <= options_.maxGyroStd))
        return false;
    if (rest_.count == 0)
        return true;
    const std::array<double, 3> mean = window.mean();
    for (int a = 0; a < 3; ++a)
        if (!(std::abs(mean[a] - restFirst_[a]) <= options_.maxGyroStep))
            return false;
    return true;
}

bool GyroBiasEstimator::flush() {
    const bool changed = closeRest();
    detector_.reset();
    window_ = {};
    rest_ = {};
    lastNs_.reset();
    return changed;
}

bool GyroBiasEstimator::closeRest() {
    const Sums rest = rest_;
    rest_ = {};
    if (rest.count < 3 ||
        spanSeconds(rest.firstNs, rest.lastNs, rest.count) < options_.minRestSeconds)
        return false;
    return useRest(rest);
}

bool GyroBiasEstimator::useRest(const Sums& sums) {
    GyroRest rest;
    rest.mean = sums.mean();
    for (double m : rest.mean)
        if (!std::isfinite(m))
            return false;
    for (double m : rest.mean) {
        if (std::abs(m) > options_.maxBias) {
            ++estimate_.rejected;
            return false;
        }
    }
    if (sums.temperatures > 0)
        rest.temperatureC = sums.temperatureSum / sums.temperatures;
    rest.samples = sums.count;
    rest.firstNs = sums.firstNs;
    rest.lastNs = sums.lastNs;
    rests_[next_] = rest;
    next_ = (next_ + 1) % kRests;
    kept_ = std::min(kept_ + 1, kRests);
    ++estimate_.restsSeen;
    updateEstimate();
    return true;
}

void GyroBiasEstimator::updateEstimate() {
    std::array<std::array<double, 3>, kRests> means{};
    for (size_t i = 0; i < kept_; ++i)
        means[i] = referred(rests_[i]);
    std::array<double, 3> median{};
    for (int a = 0; a < 3; ++a) {
        std::array<double, kRests> values{};
        for (size_t i = 0; i < kept_; ++i)
            values[i] = means[i][a];
        median[a] = medianOf(values, kept_);
    }
    std::array<double, 3> sum{};
    double temperatureSum = 0, temperatures = 0;
    unsigned inliers = 0;
    for (size_t i = 0; i < kept_; ++i) {
        const GyroRest& rest = rests_[i];
        bool agrees = true;
        for (int a = 0; a < 3; ++a)
            agrees = agrees && std::abs(means[i][a] - median[a]) <= options_.agreeRadS;
        if (!agrees)
            continue;
        for (int a = 0; a < 3; ++a)
            sum[a] += means[i][a];
        if (std::isfinite(rest.temperatureC)) {
            temperatureSum += rest.temperatureC;
            ++temperatures;
        }
        ++inliers;
    }
    estimate_.kept = static_cast<unsigned>(kept_);
    estimate_.rests = inliers;
    estimate_.settled = inliers >= options_.minRests;
    // With an even count the median may sit between two clusters and
    // agree with neither: the estimate is then unknown until the next rest.
    for (int a = 0; a < 3; ++a)
        estimate_.bias[a] =
            inliers > 0 ? sum[a] / inliers : std::numeric_limits<double>::quiet_NaN();
    estimate_.temperatureC =
        temperatures > 0 ? temperatureSum / temperatures : std::numeric_limits<double>::quiet_NaN();
}

} // namespace accel
