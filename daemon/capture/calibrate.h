// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/capture.h"
#include "capture/screening.h"
#include "fit/fit.h"
#include "fit/six_position.h"

namespace accel {

struct CalibrateOptions {
    // Local g, m/s^2.  Overrides capture.gravity; when neither is given,
    // latitude/altitude (WGS-84 normal gravity) are used; failing that,
    // 9.80665 as an explicit, warned default.
    std::optional<double> gravity;
    std::optional<double> latitudeDeg;
    std::optional<double> altitudeM;
    // Overrides capture.scale (m/s^2 per count) when set.
    std::optional<double> scale;
    ScreeningOptions screening;
    // Drop rejected poses and fit the rest (when nine or more remain and
    // they span) instead of failing.  Default: only for recordings.
    std::optional<bool> dropRejectedPoses;
    int maxIterations = 50;
};

// Where the g used came from.
enum class GravitySource { Option, Capture, Location, Default };
const char* gravitySourceName(GravitySource source); // "option", "capture", "location", "default"

// One pose as the report shows it.
struct PoseSummary {
    size_t pose = 0; // 1-based index into the capture
    std::string label;
    Vec3 meanCounts = Vec3::Zero();
    Vec3 stdCounts = Vec3::Zero();
    size_t count = 0;   // samples averaged
    size_t dropped = 0; // invalid samples removed
    size_t total = 0;
    double residual = 0; // |A| - g at this pose after the fit, m/s^2 (zero-ish by construction)
};

struct CalibrationReport {
    FitResult fit;
    double scale = 0;
    double gravity = 0;
    GravitySource gravitySource = GravitySource::Default;
    double designConditioning = 0;
    std::vector<PoseSummary> poses;
    std::optional<SixPositionResult> sixPosition;
    // RMS of |A| - g of the six-position model at the poses it did not use
    // (the tilts), m/s^2; at all poses when there are no others.
    std::optional<double> sixPositionRms;
    std::vector<std::string> warnings;
    std::vector<PoseRejection> rejections; // poses dropped (only with dropRejectedPoses)
};

struct CalibrationFailure {
    std::string reason;
    std::vector<PoseRejection> rejections;
};

/*
 * Screening, design check, fit, plausibility: the whole offline pipeline.
 * The calibration (S, O) is in the capture's units: V = counts x scale.
 */
std::expected<CalibrationReport, CalibrationFailure> calibrate(const Capture& capture,
                                                               const CalibrateOptions& options);

/*
 * {"status": "ok", "S": [[..],[..],[..]], "O": [..], "scale", "g",
 *  "g_source", "residual_rms", "iterations", "converged", "conditioning"
 *  (design), "fit_conditioning", "loo_rms"/"loo_max" (poses > 9),
 *  "six_position": {"bias", "scale", "rms"}, "six_position_rms",
 *  "poses": [{"pose", "label", "mean", "std", "count", "dropped", "total",
 *  "residual"}], "warnings": [..], "rejections": [..]}
 * All accelerations in m/s^2.
 */
nlohmann::json reportToJson(const CalibrationReport& report);

// {"status": "rejected", "reason": .., "rejections": [{"pose", "label", "reason"}]}
nlohmann::json failureToJson(const CalibrationFailure& failure);

} // namespace accel
