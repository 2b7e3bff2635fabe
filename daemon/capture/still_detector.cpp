// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/still_detector.h"

#include <algorithm>
#include <cmath>

namespace accel {

namespace {

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

} // namespace

// Two passes: the spread is tiny next to the mean.
WindowStats windowStats(RawSamples counts, double scale) {
    WindowStats stats;
    const double n = static_cast<double>(counts.size());
    for (const auto& c : counts)
        for (int a = 0; a < 3; ++a)
            stats.mean[a] += c[a];
    for (int a = 0; a < 3; ++a)
        stats.mean[a] /= n;
    for (int a = 0; a < 3; ++a) {
        double sum = 0;
        for (const auto& c : counts) {
            const double d = c[a] - stats.mean[a];
            sum += d * d;
        }
        stats.maxStd = std::max(stats.maxStd, std::sqrt(sum / std::max(1.0, n - 1)) * scale);
        stats.mean[a] *= scale;
    }
    return stats;
}

StillDetector::StillDetector(const StillOptions& options) : options_(options) {
}

void StillDetector::reset() {
    *this = StillDetector(options_);
}

StillDetector::Verdict StillDetector::add(int64_t timestampNs,
                                          const std::array<double, 3>& reading) {
    Verdict verdict = Verdict::Pending;
    const int64_t windowNs = static_cast<int64_t>(options_.windowSeconds * 1e9);
    if (windowSize_ > 0 && timestampNs - windowFirstNs_ >= windowNs)
        verdict = closeWindow(); // this reading begins the next window
    if (windowSize_ == 0) {
        windowBegin_ = count_;
        windowFirstNs_ = timestampNs;
        windowOrigin_ = reading;
        sum_ = {};
        squares_ = {};
    } else {
        lastStepNs_ = timestampNs - lastNs_;
    }
    for (int a = 0; a < 3; ++a) {
        const double d = reading[a] - windowOrigin_[a];
        sum_[a] += d;
        squares_[a] += d * d;
    }
    ++windowSize_;
    lastNs_ = timestampNs;
    ++count_;
    return verdict;
}

StillDetector::Verdict StillDetector::finish() {
    const int64_t windowNs = static_cast<int64_t>(options_.windowSeconds * 1e9);
    if (windowSize_ < 2 || lastNs_ - windowFirstNs_ + lastStepNs_ < windowNs)
        return Verdict::Pending;
    return closeWindow();
}

StillDetector::Verdict StillDetector::closeWindow() {
    const double n = static_cast<double>(windowSize_);
    std::array<double, 3> mean{};
    double maxStd = 0;
    for (int a = 0; a < 3; ++a) {
        mean[a] = windowOrigin_[a] + sum_[a] / n;
        const double variance =
            std::max(0.0, (squares_[a] - sum_[a] * sum_[a] / n) / std::max(1.0, n - 1));
        maxStd = std::max(maxStd, std::sqrt(variance));
    }
    const bool quiet = windowSize_ >= 3 && maxStd <= options_.maxStd;
    const uint64_t end = windowBegin_ + windowSize_;
    Verdict verdict = Verdict::Moved;
    if (quiet && still() && distance(mean, runMean_) <= options_.maxDrift) {
        runEnd_ = end;
        runLastNs_ = lastNs_;
        verdict = Verdict::Still;
    } else if (quiet) {
        // A new run: the first still window, or the board slid and settled
        // elsewhere (which is motion as far as the old run is concerned).
        verdict = still() ? Verdict::Moved : Verdict::Still;
        runBegin_ = windowBegin_;
        runEnd_ = end;
        runFirstNs_ = windowFirstNs_;
        runLastNs_ = lastNs_;
        runMean_ = mean;
    } else {
        runBegin_ = runEnd_ = end;
    }
    windowSize_ = 0;
    windowBegin_ = end;
    return verdict;
}

double StillDetector::stillSeconds() const {
    const uint64_t n = runEnd_ - runBegin_;
    if (n < 2)
        return 0;
    return static_cast<double>(runLastNs_ - runFirstNs_) / 1e9 * static_cast<double>(n) /
           static_cast<double>(n - 1);
}

std::optional<SampleRange> findStillWindow(RawSamples counts, double rateHz, double scale,
                                           const StillOptions& options) {
    if (rateHz <= 0 || scale <= 0 || counts.empty())
        return std::nullopt;
    const size_t minSamples = static_cast<size_t>(std::ceil(options.minStillSeconds * rateHz));

    // The samples' own clock: sample i at i / rate.
    StillDetector detector(options);
    SampleRange best;
    auto keepLongest = [&] {
        if (detector.still() && detector.runEnd() - detector.runBegin() > best.size())
            // Reading indices of this recording, which fits in memory: size_t.
            best = {static_cast<size_t>(detector.runBegin()),
                    static_cast<size_t>(detector.runEnd())};
    };
    for (size_t i = 0; i < counts.size(); ++i) {
        const std::array<double, 3> reading = {counts[i][0] * scale, counts[i][1] * scale,
                                               counts[i][2] * scale};
        const auto t = static_cast<int64_t>(std::llround(static_cast<double>(i) * 1e9 / rateHz));
        if (detector.add(t, reading) != StillDetector::Verdict::Pending)
            keepLongest();
    }
    if (detector.finish() != StillDetector::Verdict::Pending)
        keepLongest();
    if (best.size() == 0 || best.size() < minSamples)
        return std::nullopt;
    return best;
}

std::vector<SampleRange> findStillIntervals(RawSamples counts, double rateHz,
                                            const IntervalOptions& options) {
    std::vector<SampleRange> intervals;
    const size_t n = counts.size();
    if (rateHz <= 0 || n == 0)
        return intervals;

    // imu_tk: an odd window of at least 11 samples, centred on each sample.
    size_t window =
        std::max<size_t>(11, static_cast<size_t>(std::lround(options.windowSeconds * rateHz)));
    if (window % 2 == 0)
        ++window;
    const size_t h = window / 2;
    if (window >= n)
        return intervals;

    // Prefix sums of the counts and their squares, taken relative to the
    // first sample so that the running sums stay small and exact enough.
    const std::array<double, 3> origin = counts[0];
    std::vector<std::array<double, 6>> prefix(n + 1);
    for (size_t i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) {
            const double d = counts[i][a] - origin[a];
            prefix[i + 1][a] = prefix[i][a] + d;
            prefix[i + 1][3 + a] = prefix[i][3 + a] + d * d;
        }
    }
    // Norm of the per-axis unbiased variance over [begin, end).
    auto varianceNorm = [&](size_t begin, size_t end) {
        const double m = static_cast<double>(end - begin);
        double sum = 0;
        for (int a = 0; a < 3; ++a) {
            const double s = prefix[end][a] - prefix[begin][a];
            const double s2 = prefix[end][3 + a] - prefix[begin][3 + a];
            const double var = std::max(0.0, (s2 - s * s / m) / (m - 1));
            sum += var * var;
        }
        return std::sqrt(sum);
    };

    double reference = 0;
    if (options.initStaticSeconds) {
        const size_t initSamples = std::clamp<size_t>(
            static_cast<size_t>(std::lround(*options.initStaticSeconds * rateHz)), 2, n);
        reference = varianceNorm(0, initSamples);
    } else {
        std::vector<double> norms;
        norms.reserve(n - 2 * h);
        for (size_t i = h; i + h < n; ++i)
            norms.push_back(varianceNorm(i - h, i + h + 1));
        std::nth_element(norms.begin(), norms.begin() + norms.size() / 10, norms.end());
        reference = norms[norms.size() / 10];
    }
    const double threshold = options.thresholdMultiplier * reference;
    const size_t minSamples =
        std::max<size_t>(1, static_cast<size_t>(std::lround(options.minIntervalSeconds * rateHz)));
    const size_t trim = static_cast<size_t>(std::lround(options.trimSeconds * rateHz));

    auto close = [&](size_t begin, size_t end) {
        if (end - begin < minSamples)
            return;
        if (end - begin <= 2 * trim)
            return;
        intervals.push_back({begin + trim, end - trim});
    };

    bool lookingForStart = true;
    size_t start = 0;
    for (size_t i = h; i + h < n; ++i) {
        const bool still = varianceNorm(i - h, i + h + 1) < threshold;
        if (lookingForStart && still) {
            start = i;
            lookingForStart = false;
        } else if (!lookingForStart && !still) {
            close(start, i);
            lookingForStart = true;
        }
    }
    if (!lookingForStart)
        close(start, n - h - 1);
    return intervals;
}

} // namespace accel
