// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/pose_samples.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "capture/screening.h"
#include "fit/gravity.h"

namespace accel {

namespace {

// Beyond any MPU6050 full-scale range (+-16 g): not a reading.
constexpr double kMaxAcceleration = 16 * kStandardGravity;
// MAD to the standard deviation of normal noise.
constexpr double kMadToSigma = 1.4826;

bool valueInRange(double value, const SampleUnits& range) {
    if (range.units == CaptureUnits::Counts) {
        const double count = value - range.countOffset;
        return (range.meansOnly || value == std::trunc(value)) && count >= kCountMin &&
               count <= kCountMax;
    }
    return std::abs(value * range.scale) <= kMaxAcceleration;
}

// Per axis, how far from the median a sample may lie: nullopt with too few.
std::optional<std::array<std::pair<double, double>, 3>>
outlierLimits(std::span<const std::array<double, 3>> samples) {
    if (samples.size() < kMinSamplesForOutliers)
        return std::nullopt;
    std::array<std::pair<double, double>, 3> limits{};
    std::vector<double> values(samples.size());
    Vec3 centre;
    std::array<double, 3> mads{};
    for (int a = 0; a < 3; ++a) {
        for (size_t i = 0; i < samples.size(); ++i)
            values[i] = samples[i][a];
        centre[a] = medianInPlace(values);
        for (size_t i = 0; i < samples.size(); ++i)
            values[i] = std::abs(samples[i][a] - centre[a]);
        mads[a] = medianInPlace(values);
    }
    const double floor = kOutlierFloor * centre.norm();
    for (int a = 0; a < 3; ++a)
        limits[a] = {centre[a], std::max(kOutlierMads * kMadToSigma * mads[a], floor)};
    return limits;
}

bool isOutlier(const std::array<double, 3>& s,
               const std::array<std::pair<double, double>, 3>& limits) {
    for (int a = 0; a < 3; ++a)
        if (limits[a].second > 0 && std::abs(s[a] - limits[a].first) > limits[a].second)
            return true;
    return false;
}

} // namespace

std::string DroppedSamples::describe(CaptureUnits units) const {
    std::vector<std::string> parts;
    if (nonNumeric > 0)
        parts.push_back(fmt::format("{} not numbers", nonNumeric));
    if (outOfRange > 0)
        parts.push_back(fmt::format("{} {}", outOfRange,
                                    units == CaptureUnits::Counts ? "not integers within int16"
                                                                  : "beyond 16 g"));
    if (outliers > 0)
        parts.push_back(
            fmt::format("{} gross outliers (more than 1 g from the pose's median)", outliers));
    if (malformed > 0)
        parts.push_back(fmt::format("{} malformed rows (not [x, y, z])", malformed));
    std::string out;
    for (size_t i = 0; i < parts.size(); ++i)
        out += (i ? ", " : "") + parts[i];
    return out;
}

bool sampleInRange(const std::array<double, 3>& sample, const SampleUnits& range) {
    return std::all_of(sample.begin(), sample.end(),
                       [&](double v) { return std::isfinite(v) && valueInRange(v, range); });
}

KeptSamples keepSensorSamples(std::span<const std::array<double, 3>> samples,
                              const SampleUnits& range, size_t malformed) {
    KeptSamples kept;
    kept.dropped.malformed = malformed;
    std::vector<std::array<double, 3>> inRange;
    inRange.reserve(samples.size());
    for (const auto& s : samples) {
        if (!std::all_of(s.begin(), s.end(), [](double v) { return std::isfinite(v); }))
            ++kept.dropped.nonNumeric;
        else if (!sampleInRange(s, range))
            ++kept.dropped.outOfRange;
        else
            inRange.push_back(
                {s[0] - range.countOffset, s[1] - range.countOffset, s[2] - range.countOffset});
    }
    const auto limits = range.meansOnly ? std::nullopt : outlierLimits(inRange);
    if (!limits) {
        kept.samples = std::move(inRange);
        return kept;
    }
    kept.samples.reserve(inRange.size());
    for (const auto& s : inRange) {
        if (isOutlier(s, *limits))
            ++kept.dropped.outliers;
        else
            kept.samples.push_back(s);
    }
    return kept;
}

std::optional<Vec3> robustPoseMean(std::span<const std::array<double, 3>> samples) {
    std::vector<std::array<double, 3>> finite;
    finite.reserve(samples.size());
    for (const auto& s : samples)
        if (std::all_of(s.begin(), s.end(), [](double v) { return std::isfinite(v); }))
            finite.push_back(s);
    if (finite.empty())
        return std::nullopt;
    const auto limits = outlierLimits(finite);
    Vec3 sum = Vec3::Zero();
    size_t n = 0;
    for (const auto& s : finite) {
        if (limits && isOutlier(s, *limits))
            continue;
        sum += Vec3(s[0], s[1], s[2]);
        ++n;
    }
    if (n == 0)
        return std::nullopt;
    return sum / static_cast<double>(n);
}

double medianInPlace(std::span<double> values) {
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    return *middle;
}

} // namespace accel
