// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/screening.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "capture/pose_design.h"
#include "fit/design.h"

namespace accel {

namespace {

constexpr const char* kAxisNames[] = {"x", "y", "z"};

bool isValidCount(double value) {
    return std::isfinite(value) && value == std::trunc(value) && value >= kCountMin &&
           value <= kCountMax;
}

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
    std::vector<std::array<double, 3>> valid;
    valid.reserve(pose.counts.size());
    for (const auto& c : pose.counts)
        if (isValidCount(c[0]) && isValidCount(c[1]) && isValidCount(c[2]))
            valid.push_back(c);
    const size_t dropped = pose.counts.size() - valid.size();
    if (valid.size() < options.minSamples || dropped * 2 > pose.counts.size())
        return std::unexpected(
            reject(index, pose,
                   fmt::format("only {} of {} samples are valid ({} non-numeric or outside int16)",
                               valid.size(), pose.counts.size(), dropped)));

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
    out.total = pose.counts.size();
    out.dropped = dropped;
    out.count = window->size();
    out.window = *window;
    for (int a = 0; a < 3; ++a) {
        size_t rails = 0;
        double sum = 0;
        for (size_t i = window->begin; i < window->end; ++i) {
            const double v = valid[i][a];
            rails += (v == kCountMin || v == kCountMax) ? 1 : 0;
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
                            kAxisNames[a], rails)));
        if (var == 0)
            return std::unexpected(
                reject(index, pose,
                       fmt::format("axis {} is stuck at {} counts (no change over {} samples)",
                                   kAxisNames[a], mean, window->size())));
        out.meanCounts[a] = mean;
        out.stdCounts[a] =
            std::sqrt(var / static_cast<double>(std::max<size_t>(1, window->size() - 1)));
    }
    out.mean = out.meanCounts * scale;
    return out;
}

ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options) {
    ScreeningResult result;
    double rate = capture.rateHz;
    if (rate <= 0) {
        rate = 50;
        result.warnings.push_back("the capture has no rate_hz: assumed 50 Hz");
    }
    // In a recording, coming back to an orientation is normal; only a repeat
    // that is the same reading within a degree is treated as a duplicate.
    const double duplicateDeg = capture.fromRecording ? 1.0 : options.duplicateAngleDeg;
    ScreeningOptions poseOptions = options;
    poseOptions.wholePoseIsStill = options.wholePoseIsStill || capture.fromRecording;

    for (size_t i = 0; i < capture.poses.size(); ++i) {
        const RawPose& raw = capture.poses[i];
        auto pose = screenPose(raw, i + 1, capture.scale, rate, poseOptions);
        if (!pose) {
            result.rejections.push_back(std::move(pose.error()));
            continue;
        }
        if (pose->dropped > 0)
            result.warnings.push_back(fmt::format("pose {} ({}): dropped {} invalid samples", i + 1,
                                                  raw.label, pose->dropped));
        const ScreenedPose* repeat = nullptr;
        double angle = 0;
        for (const ScreenedPose& earlier : result.accepted) {
            angle = angleBetweenDeg(earlier.mean, pose->mean);
            if (angle < duplicateDeg) {
                repeat = &earlier;
                break;
            }
        }
        if (repeat) {
            result.rejections.push_back(
                {i + 1, raw.label,
                 fmt::format("repeats pose {} ({}): the directions are only {:.1f} degrees apart",
                             repeat->pose, repeat->label, angle)});
            continue;
        }
        result.accepted.push_back(std::move(*pose));
    }
    return result;
}

std::optional<std::string> checkDesignSpans(std::span<const Vec3> means) {
    if (means.size() < 9)
        return fmt::format("only {} usable poses: nine are needed for the nine parameters",
                           means.size());
    std::vector<Vec3> tilts;
    for (const Vec3& m : means)
        if (isTilt(m))
            tilts.push_back(m.normalized());
    if (tilts.empty())
        return std::string("no tilted pose: the cross-axis terms cannot be determined from faces "
                           "alone; add tilts of 20-60 degrees in three planes");

    const double conditioning = designConditioning(means);
    if (!(conditioning <= 1000)) {
        // Diagnose the usual cause: every tilt lies in one plane.
        for (int normal = 0; normal < 3; ++normal) {
            const bool allInPlane = std::all_of(tilts.begin(), tilts.end(), [&](const Vec3& t) {
                return std::abs(t[normal]) < std::sin(10.0 * M_PI / 180.0);
            });
            if (allInPlane)
                return fmt::format("all tilted poses lie in the {}-{} plane: the design does not "
                                   "determine the nine parameters; tilt in three planes",
                                   kAxisNames[(normal + 1) % 3], kAxisNames[(normal + 2) % 3]);
        }
        return fmt::format("the poses do not determine the nine parameters (conditioning {:.3g})",
                           conditioning);
    }
    return std::nullopt;
}

} // namespace accel
