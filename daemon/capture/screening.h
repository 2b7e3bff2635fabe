// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <expected>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "capture/capture.h"
#include "capture/still_detector.h"
#include "fit/model.h"

namespace accel {

// Why a pose (1-based index into the capture) was not used.
struct PoseRejection {
    size_t pose = 0;
    std::string label;
    std::string reason;
};

/*
 * Two poses whose mean directions are closer than this are one orientation:
 * a repeat.  Eight degrees is wider than a person's placement scatter on a
 * face (1-3 degrees) and narrower than any tilt a design asks for (20-60).
 */
inline constexpr double kRepeatAngleDeg = 8.0;

struct ScreeningOptions {
    StillOptions still;
    // A pose needs at least this many valid samples.
    size_t minSamples = 20;
    // The pose is already a still interval (cut out of a recording by
    // findStillIntervals()): average all of it instead of searching.
    bool wholePoseIsStill = false;
    // What the values are (screenCapture() fills these from the capture):
    // only counts are checked against int16 and its rails.
    CaptureUnits units = CaptureUnits::Counts;
    double countOffset = 0;
    // One mean per pose: nothing to screen but the numbers themselves.
    bool meansOnly = false;
};

// One pose that passed screening: the statistics of its still window.
struct ScreenedPose {
    size_t pose = 0; // 1-based index into the capture
    std::string label;
    Vec3 meanCounts = Vec3::Zero();
    Vec3 stdCounts = Vec3::Zero();
    Vec3 mean = Vec3::Zero(); // m/s^2 (meanCounts x scale)
    size_t total = 0;         // samples in the pose
    size_t dropped = 0;       // invalid samples removed (pose_samples.h: the rule)
    std::string droppedWhy;   // DroppedSamples::describe(): how many of each kind
    size_t count = 0;         // samples averaged (the still window)
    SampleRange window;       // still window, indices into the valid samples
    // Orientation group (0-based, in order of first appearance): poses
    // within kRepeatAngleDeg of each other share one.
    size_t group = 0;
    size_t repeatOf = 0; // 1-based pose this one repeats; 0 when it is the first
};

/*
 * Checks one pose: drops and counts the samples that cannot be the sensor's
 * (keepSensorSamples(), pose_samples.h: malformed rows, not a number, out of
 * range, gross outliers), then rejects it for samples at the int16 rails
 * (saturation), a stuck axis (no change at all), or no still window
 * (motion).  On success returns the statistics of the still window.
 * `scale` converts the values (less countOffset) to m/s^2.
 */
std::expected<ScreenedPose, PoseRejection> screenPose(const RawPose& pose, size_t index,
                                                      double scale, double rateHz,
                                                      const ScreeningOptions& options);

struct ScreeningResult {
    std::vector<ScreenedPose> accepted;
    std::vector<PoseRejection> rejections;
    std::vector<std::string> warnings;
    size_t distinct = 0; // orientation groups among the accepted poses
};

/*
 * Screens every pose of a capture, then groups the accepted ones by
 * orientation.  A repeat (a pose within kRepeatAngleDeg of an earlier one)
 * is a measurement, not an error: it averages noise and shows how well the
 * sensor repeats itself, so it is kept.  `scale` is the capture's, in m/s^2
 * per unit of its values.
 */
ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options);

// What a capture's values are: V = (value - countOffset) x scale, in m/s^2.
struct CaptureValues {
    CaptureUnits units = CaptureUnits::Counts;
    double scale = 0; // m/s^2 per unit of the values
    double countOffset = 0;
};

// The same, with the values taken as `values` says instead of the capture's own.
ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options,
                              const CaptureValues& values);

/*
 * Orientation groups of pose means (any units): each mean joins the group of
 * the first earlier mean within kRepeatAngleDeg, or starts its own.
 */
std::vector<size_t> orientationGroups(std::span<const Vec3> means);

/*
 * Whether the directions of the accepted poses determine the nine
 * parameters: nullopt when they do, otherwise a sentence (fewer than nine
 * poses, fewer than nine distinct orientations, no tilted pose, all tilts in
 * one plane, or ill-conditioned).  Repeats count once as orientations.
 *
 * The geometric rules describe the usual failures, but what decides is
 * whether the data determine the model: a capture that breaks one of them
 * yet measures a design conditioning of at most kDegenerateDesignLimit is
 * accepted, and `warning` (when given) receives the sentence.  Real hand
 * placement does that (six faces only, each several times a few degrees
 * apart); simulated degenerate designs measure well above the limit (the
 * figures: docs/calibration.md, "The limits, measured").
 */
std::optional<std::string> checkDesignSpans(std::span<const Vec3> means,
                                            std::string* warning = nullptr);

inline constexpr double kDegenerateDesignLimit = 150;

// int16 rails: a sample at either is saturated.
inline constexpr double kCountMin = -32768;
inline constexpr double kCountMax = 32767;

} // namespace accel
