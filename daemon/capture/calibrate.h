// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/capture.h"
#include "capture/screening.h"
#include "fit/fit.h"
#include "fit/gravity.h"
#include "fit/six_position.h"

namespace accel {

struct CalibrateOptions {
    // Local g.  A value overrides capture.gravity; when neither is given,
    // the location (WGS-84 normal gravity) is used; failing that, kStandardGravity as
    // an explicit, warned default.
    GravitySetting gravity;
    // Overrides capture.scale (m/s^2 per count) when set.
    std::optional<double> scale;
    // What the values are, and the offset of offset-binary counts.  Unset:
    // the capture's own (an accelcal-capture/1 file holds counts); for a
    // recording or means file, detected from |v| and said in a warning.
    std::optional<CaptureUnits> units;
    std::optional<double> countOffset;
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
    size_t count = 0;       // samples averaged
    size_t dropped = 0;     // invalid samples removed
    std::string droppedWhy; // how many of each kind (pose_samples.h)
    size_t total = 0;
    double residual = 0; // |A| - g at this pose after the fit, m/s^2 (zero-ish by construction)
    size_t repeatOf = 0; // 1-based pose whose orientation this one repeats; 0: none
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
    CaptureUnits units = CaptureUnits::Counts;
    double countOffset = 0;
    size_t distinct = 0; // orientations among the poses fitted
    size_t repeats = 0;  // poses that repeat an earlier orientation (poses - distinct)
    /*
     * How well the sensor repeats itself, m/s^2: the RMS spread of |A| - g
     * between the poses of one orientation (about each group's own mean,
     * pooled over the groups with repeats).  Placement scatter of a few
     * degrees moves |A| by far less than this, so it measures the offset's
     * repeatability and the noise of a pose mean.  Unset without repeats.
     */
    std::optional<double> repeatSpread;
    // The die temperature of the poses that carry one, degC: their mean and
    // their spread (max - min).  Unset when none does.
    std::optional<double> temperatureC;
    std::optional<double> temperatureSpreadC;
    // kWorstOffsetDriftMgPerC x the spread, m/s^2: the most the warm-up can
    // have biased the fit.  Unset with the spread.
    std::optional<double> thermalBias;
};

/*
 * The warm-up rule (issue 16, docs/calibration.md "Temperature"): the poses'
 * die temperatures spread by s degC move the offset between poses by up to
 * kWorstOffsetDriftMgPerC * s (the datasheet's worst zero-g drift,
 * PS-MPU-6000A 6.2: +-60 mg over 0-70 degC on Z).  When that exceeds the
 * accuracy the report states, the leave-one-out RMS (or, for nine distinct
 * orientations, which state none, kThermalBiasLimitMg), the fit is refused:
 * its accuracy figure would not hold.
 */
inline constexpr double kWorstOffsetDriftMgPerC = 0.9;
inline constexpr double kThermalBiasLimitMg = 1.0;

struct CalibrationFailure {
    std::string reason;
    std::vector<PoseRejection> rejections;
};

/*
 * Screening, design check, fit, plausibility: the whole offline pipeline.
 * The calibration (S, O) is in the capture's units: V = (value - offset) x
 * scale, scale kStandardGravity for values in g and 1 for m/s^2.  Before anything
 * else the magnitude of the readings is checked against g: a wrong unit or
 * scale fails with one reason naming the cause and the option that fixes
 * it, instead of a rejection per pose.
 */
std::expected<CalibrationReport, CalibrationFailure> calibrate(const Capture& capture,
                                                               const CalibrateOptions& options);

/*
 * The calibration's JSON shape, its one writer: {"S": [[..],[..],[..]] (3
 * rows of 3), "O": [..] (m/s^2)}.  Fit reports, Show, status and export all
 * write a model through it.
 */
nlohmann::json modelToJson(const CalibrationModel& model);

// out[key] = *value, when there is one: the optional members of a report or
// a request.
template <typename T>
void setIfPresent(nlohmann::json& out, const char* key, const std::optional<T>& value) {
    if (value)
        out[key] = *value;
}

/*
 * modelToJson()'s members and {"status": "ok", "scale", "g",
 *  "g_source", "residual_rms", "iterations", "converged", "conditioning"
 *  (design), "fit_conditioning", "loo_rms"/"loo_max" (poses > 9),
 *  "six_position": {"bias", "scale", "rms"}, "six_position_rms",
 *  "poses": [{"pose", "label", "mean", "std", "count", "dropped",
 *  "dropped_why" (when dropped > 0), "total", "residual"}], "warnings": [..], "rejections": [..]}
 * All accelerations in m/s^2.
 */
nlohmann::json reportToJson(const CalibrationReport& report);

// Unsigned 16-bit counts centred on 32768 (imu_tk's Xsens data): every axis
// of every mean reads within 20480 of the middle (a 16-bit part at +-2 g
// reads 32768 +- 16384 plus its offset).
bool looksOffsetBinary(std::span<const Vec3> means);

/*
 * The unit and scale of a capture as calibrate() takes them: the stated
 * ones, or detected from the median |v| of the pose means (about 1: g;
 * about 9.8: m/s^2; else counts, offset-binary when every axis reads about
 * 32768).  Fails with one sentence when |V| is not gravity within 25 %.
 * `notes` receives what was assumed.
 */
std::expected<CaptureValues, std::string> resolveUnits(const Capture& capture,
                                                       const CalibrateOptions& options,
                                                       double gravity,
                                                       std::vector<std::string>& notes);

// {"status": "rejected", "reason": .., "rejections": [{"pose", "label", "reason"}]}
nlohmann::json failureToJson(const CalibrationFailure& failure);

} // namespace accel
