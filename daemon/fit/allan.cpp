// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/allan.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace accel::fit {
namespace {

// IEEE Std 952-1997, C.1: the Allan deviation of flicker noise is
// B sqrt(2 ln 2 / pi) = 0.664 B at its floor.
constexpr double kFlickerFloor = 0.664;
constexpr size_t kMinSamples = 100;
constexpr double kPointsPerDecade = 10;
constexpr double kSlopeTolerance = 0.1;

// The cluster sizes m: about ten a decade, each once, up to (N - 1) / 3.
std::vector<size_t> clusterSizes(size_t samples) {
    std::vector<size_t> sizes;
    const size_t largest = (samples - 1) / 3;
    for (double e = 0;; e += 1 / kPointsPerDecade) {
        const size_t m = size_t(std::llround(std::pow(10.0, e)));
        if (m > largest)
            break;
        if (sizes.empty() || m != sizes.back())
            sizes.push_back(m);
    }
    return sizes;
}

} // namespace

std::vector<AllanPoint> allanDeviation(std::span<const double> x, double rateHz) {
    std::vector<AllanPoint> curve;
    if (x.size() < 4 || !(rateHz > 0))
        return curve;
    // theta in long double: over a million samples the sums of a biased
    // signal are large beside the second differences taken of them.
    std::vector<long double> theta(x.size() + 1, 0);
    for (size_t i = 0; i < x.size(); ++i)
        theta[i + 1] = theta[i] + x[i] / rateHz;
    const size_t n = theta.size();
    for (size_t m : clusterSizes(x.size())) {
        const double tau = double(m) / rateHz;
        long double sum = 0;
        for (size_t k = 0; k + 2 * m < n; ++k) {
            const long double d = theta[k + 2 * m] - 2 * theta[k + m] + theta[k];
            sum += d * d;
        }
        const double terms = double(n - 2 * m);
        curve.push_back({tau, std::sqrt(double(sum) / (2 * tau * tau * terms))});
    }
    return curve;
}

Result<NoiseFigures> noiseFigures(std::span<const double> x, double rateHz) {
    if (x.size() < kMinSamples)
        return fail(ErrorKind::Rejected,
                    fmt::format("{} samples at rest: an Allan deviation needs at least {}",
                                x.size(), kMinSamples));
    if (!(rateHz > 0) || !std::isfinite(rateHz))
        return fail(ErrorKind::InvalidArgs, "the sample rate is not a positive number");
    for (double v : x)
        if (!std::isfinite(v))
            return fail(ErrorKind::InvalidArgs, "a reading is not a finite number");
    const std::vector<AllanPoint> curve = allanDeviation(x, rateHz);
    if (curve.size() < 3)
        return fail(ErrorKind::Rejected, "too short a recording for an Allan deviation");

    NoiseFigures figures;
    /*
     * White noise: the shortest tau where the local log-log slope is within
     * 0.1 of -1/2, else where it is nearest.  Shortest, because there the
     * curve averages the most clusters (at long tau a segment's slope is
     * -1/2 by chance as often as not); not the very first, because a chip's
     * low-pass filter flattens the curve below its time constant.
     */
    double bestSlopeGap = INFINITY;
    for (size_t i = 0; i + 1 < curve.size(); ++i) {
        if (curve[i].sigma <= 0 || curve[i + 1].sigma <= 0)
            continue;
        const double slope = std::log(curve[i + 1].sigma / curve[i].sigma) /
                             std::log(curve[i + 1].tau / curve[i].tau);
        const double gap = std::abs(slope + 0.5);
        if (gap < bestSlopeGap) {
            bestSlopeGap = gap;
            // The line through the segment's midpoint, read at 1 s.
            const double tau = std::sqrt(curve[i].tau * curve[i + 1].tau);
            const double sigma = std::sqrt(curve[i].sigma * curve[i + 1].sigma);
            figures.whiteNoise = sigma * std::sqrt(tau);
        }
        if (gap < kSlopeTolerance)
            break;
    }
    const auto floor =
        std::min_element(curve.begin(), curve.end(), [](const AllanPoint& a, const AllanPoint& b) {
            return a.sigma < b.sigma;
        });
    figures.biasInstability = floor->sigma / kFlickerFloor;
    figures.biasInstabilityTau = floor->tau;
    figures.floorAtLongestTau = floor == curve.end() - 1;
    return figures;
}

} // namespace accel::fit
