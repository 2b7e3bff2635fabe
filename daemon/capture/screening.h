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

struct ScreeningOptions {
    StillOptions still;
    // Two poses whose mean directions are closer than this are duplicates.
    double duplicateAngleDeg = 8.0;
    // A pose needs at least this many valid samples.
    size_t minSamples = 20;
    // The pose is already a still interval (cut out of a recording by
    // findStillIntervals()): average all of it instead of searching.
    bool wholePoseIsStill = false;
};

// One pose that passed screening: the statistics of its still window.
struct ScreenedPose {
    size_t pose = 0; // 1-based index into the capture
    std::string label;
    Vec3 meanCounts = Vec3::Zero();
    Vec3 stdCounts = Vec3::Zero();
    Vec3 mean = Vec3::Zero(); // m/s^2 (meanCounts x scale)
    size_t total = 0;         // samples in the pose
    size_t dropped = 0;       // invalid samples removed (non-numeric, out of int16)
    size_t count = 0;         // samples averaged (the still window)
    SampleRange window;       // still window, indices into the valid samples
};

/*
 * Checks one pose: drops and counts invalid samples (non-finite, not an
 * integer, outside int16), then rejects it for samples at the int16 rails
 * (saturation), a stuck axis (no change at all), or no still window
 * (motion).  On success returns the statistics of the still window.
 */
std::expected<ScreenedPose, PoseRejection> screenPose(const RawPose& pose, size_t index,
                                                      double scale, double rateHz,
                                                      const ScreeningOptions& options);

struct ScreeningResult {
    std::vector<ScreenedPose> accepted;
    std::vector<PoseRejection> rejections;
    std::vector<std::string> warnings;
};

/*
 * Screens every pose of a capture, then rejects duplicates (a pose whose
 * direction repeats an earlier accepted one; with `fromRecording` captures,
 * where revisiting an orientation is normal, only exact repeats of the
 * same reading within noise are).
 */
ScreeningResult screenCapture(const Capture& capture, const ScreeningOptions& options);

/*
 * Whether the directions of the accepted poses determine the nine
 * parameters: nullopt when they do, otherwise a sentence (fewer than nine
 * poses, no tilted pose, all tilts in one plane, or ill-conditioned).
 */
std::optional<std::string> checkDesignSpans(std::span<const Vec3> means);

// int16 rails: a sample at either is saturated.
inline constexpr double kCountMin = -32768;
inline constexpr double kCountMax = 32767;

} // namespace accel
