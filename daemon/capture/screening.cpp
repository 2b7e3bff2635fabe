// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/screening.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "base/units.h"
#include "capture/pose_design.h"
#include "capture/pose_samples.h"
#include "fit/design.h"

namespace accel {

namespace {

PoseRejection reject(size_t index, const RawPose& pose, std::string reason) {
    return PoseRejection{index, pose.label, std::move(reason)};
}

// Largest per-axis standard deviation of all samples, m/s^2: how much the
// board moved, for the rejection message.
double overallSpread(const std::vector<std::array<double, 3>>& counts, double scale) {
    double worst = 0;
    for (int a = 0; a < 3; ++a) {
        double mean = 0;
        for (const auto& c : counts)
            mean += c[a];
        mean /= static_cast<double>(counts.size());
        double sum = 0;
        for (const auto& c : counts)
            sum += (c[a] - mean) * (c[a] - mean);
        worst = std::max(worst, std::sqrt(sum / static_cast<double>(counts.size())) * scale);
    }
    return worst;
}

// A pose is a tilt when its direction is more than 20 degrees from every axis.
bool isTilt(const Vec3& mean) {
    const double norm = mean.norm();
    return norm > 0 && mean.cwiseAbs().maxCoeff() / norm < std::cos(20.0 * M_PI / 180.0);
}

} // namespace

std::expected<ScreenedPose, PoseRejection> screenPose(const RawPose& pose, size_t index,
                                                      double scale, double rateHz,
                                                      const ScreeningOptions& options) {
    const SampleUnits units{options.units, options.countOffset, scale, options.meansOnly};
    KeptSamples kept = keepSensorSamples(pose.counts, units, pose.malformed);
    const std::vector<std::array<double, 3>>& valid = kept.samples;
    const std::string why = kept.dropped.describe(options.units);
    const size_t total = pose.counts.size() + pose.malformed;
    const size_t dropped = total - valid.size();
    const size_t needed = options.meansOnly ? 1 : options.minSamples;
    if (total == 0)
        return std::unexpected(reject(index, pose, "no samples"));
    if (valid.empty() || (dropped > 0 && dropped * 2 > total))
        return std::unexpected(
            reject(index, pose,
                   fmt::format("only {} of {} samples are valid ({})", valid.size(), total, why)));
    if (valid.size() < needed)
        return std::unexpected(reject(
            index, pose,
            fmt::format("only {} valid samples{}: a pose needs at least {} ({:.1f} s at 50 Hz)",
                        valid.size(), dropped > 0 ? " (" + why + " dropped)" : std::string(),
                        needed, static_cast<double>(needed) / 50.0)));

    if (options.meansOnly) {
        ScreenedPose out;
        out.pose = index;
        out.label = pose.label;
        out.total = out.count = 1;
        out.window = {0, 1};
        out.meanCounts = Vec3(valid[0][0], valid[0][1], valid[0][2]);
        out.mean = out.meanCounts * scale;
        return out;
    }

    const auto window = options.wholePoseIsStill
                            ? std::optional<SampleRange>(SampleRange{0, valid.size()})
                            : findStillWindow(valid, rateHz, scale, options.still);
    if (!window)
        return std::unexpected(reject(
            index, pose,
            fmt::format("never still for {:.1f} s (moving: spread up to {:.3f} m/s^2); hold the "
                        "board still and capture again",
                        options.still.minStillSeconds, overallSpread(valid, scale))));

    ScreenedPose out;
    out.pose = index;
    out.label = pose.label;
    out.total = total;
    out.dropped = dropped;
    out.droppedWhy = why;
    out.count = window->size();
    out.window = *window;
    for (int a = 0; a < 3; ++a) {
        size_t rails = 0;
        double sum = 0;
        for (size_t i = window->begin; i < window->end; ++i) {
            const double v = valid[i][a];
            rails +=
                options.units == CaptureUnits::Counts && (v == kCountMin || v == kCountMax) ? 1 : 0;
            sum += v;
        }
        const double mean = sum / static_cast<double>(window->size());
        double var = 0;
        for (size_t i = window->begin; i < window->end; ++i)
            var += (valid[i][a] - mean) * (valid[i][a] - mean);
        if (rails > 0)
            return std::unexpected(reject(
                index, pose,
                fmt::format("axis {} is saturated ({} samples at the int16 rail): the sensor is "
                            "over its full-scale range",
                            kAxisName[a], rails)));
        if (var == 0)
            return std::unexpected(
                reject(index, pose,
                       fmt::format("axis {} is stuck at {} (no change over {} samples)",
                                   kAxisName[a], mean, window->size())));
        out.meanCounts[a] = mean;
        out.stdCounts[a] =
            std::sqrt(var / static_cast<double>(std::max<size_t>(1, window->size() - 1)));
    }
    out.mean = out.meanCounts * scale;
    return out;
}

ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options) {
    return screenCapture(capture, options,
                         CaptureValues{capture.units, capture.scale, capture.countOffset});
}

ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options,
                              const CaptureValues& values) {
    ScreeningResult result;
    double rate = capture.rateHz;
    if (rate <= 0 && !capture.meansOnly) {
        rate = 50;
        result.warnings.push_back("the capture has no rate_hz: assumed 50 Hz");
    }
    ScreeningOptions poseOptions = options;
    poseOptions.wholePoseIsStill = options.wholePoseIsStill || capture.fromRecording;
    poseOptions.units = values.units;
    poseOptions.countOffset = values.countOffset;
    poseOptions.meansOnly = capture.meansOnly;

    std::vector<Vec3> firsts; // the first mean of each orientation group
    std::vector<size_t> firstPose;
    for (size_t i = 0; i < capture.poses.size(); ++i) {
        const RawPose& raw = capture.poses[i];
        auto pose = screenPose(raw, i + 1, values.scale, rate, poseOptions);
        if (!pose) {
            result.rejections.push_back(std::move(pose.error()));
            continue;
        }
        if (pose->dropped > 0)
            result.warnings.push_back(fmt::format("pose {} ({}): dropped {} invalid samples ({})",
                                                  i + 1, raw.label, pose->dropped,
                                                  pose->droppedWhy));
        pose->group = firsts.size();
        for (size_t g = 0; g < firsts.size(); ++g) {
            if (angleBetweenDeg(firsts[g], pose->mean) < kRepeatAngleDeg) {
                pose->group = g;
                pose->repeatOf = firstPose[g];
                break;
            }
        }
        if (pose->group == firsts.size()) {
            firsts.push_back(pose->mean);
            firstPose.push_back(pose->pose);
        }
        result.accepted.push_back(std::move(*pose));
    }
    result.distinct = firsts.size();
    return result;
}

std::vector<size_t> orientationGroups(std::span<const Vec3> means) {
    std::vector<size_t> groups(means.size());
    std::vector<Vec3> firsts;
    for (size_t i = 0; i < means.size(); ++i) {
        groups[i] = firsts.size();
        for (size_t g = 0; g < firsts.size(); ++g) {
            if (angleBetweenDeg(firsts[g], means[i]) < kRepeatAngleDeg) {
                groups[i] = g;
                break;
            }
        }
        if (groups[i] == firsts.size())
            firsts.push_back(means[i]);
    }
    return groups;
}

namespace {

// The geometric reason a design may not determine the nine parameters.
std::optional<std::string> designGeometry(std::span<const Vec3> means) {
    const std::vector<size_t> groups = orientationGroups(means);
    const size_t distinct =
        groups.empty() ? 0 : *std::max_element(groups.begin(), groups.end()) + 1;
    if (distinct < 9)
        return fmt::format("only {} distinct orientations among {} usable poses (the others "
                           "repeat one within {:.0f} degrees): nine distinct orientations are "
                           "needed for the nine parameters",
                           distinct, means.size(), kRepeatAngleDeg);
    std::vector<Vec3> tilts;
    for (const Vec3& m : means)
        if (isTilt(m))
            tilts.push_back(m.normalized());
    if (tilts.empty())
        return std::string("no tilted pose: the cross-axis terms cannot be determined from faces "
                           "alone; add tilts of 20-60 degrees in three planes");
    for (int normal = 0; normal < 3; ++normal) {
        const bool allInPlane = std::all_of(tilts.begin(), tilts.end(), [&](const Vec3& t) {
            return std::abs(t[normal]) < std::sin(10.0 * M_PI / 180.0);
        });
        if (allInPlane)
            return fmt::format("all tilted poses lie in the {}-{} plane: the design does not "
                               "determine the nine parameters; tilt in three planes",
                               kAxisName[(normal + 1) % 3], kAxisName[(normal + 2) % 3]);
    }
    return std::nullopt;
}

} // namespace

std::optional<std::string> checkDesignSpans(std::span<const Vec3> means, std::string* warning) {
    if (means.size() < 9)
        return fmt::format("only {} usable poses: nine distinct orientations are needed for the "
                           "nine parameters",
                           means.size());
    const double conditioning = designConditioning(means);
    const auto geometry = designGeometry(means);
    if (geometry) {
        if (!(conditioning <= kDegenerateDesignLimit))
            return *geometry;
        if (warning)
            *warning = fmt::format("{}; but the placements differ enough to determine them "
                                   "(design conditioning {:.0f}): the cross-axis terms rest on "
                                   "those few degrees",
                                   *geometry, conditioning);
        return std::nullopt;
    }
    if (!(conditioning <= kMaxDesignConditioning))
        return fmt::format("the poses do not determine the nine parameters (conditioning {:.3g})",
                           conditioning);
    return std::nullopt;
}

} // namespace accel
