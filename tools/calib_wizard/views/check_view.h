// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/model.h"

namespace accel::cli {

/*
 * check's results as a person and a script read them (cmd_check.cpp scores
 * them; error_chart.h draws them as bars).
 */

// The calibration a check scores: S and O, the scale it was made at and its g.
struct CheckCalibration {
    CalibrationModel model;
    double scale = 0;   // m/s^2 per count
    double gravity = 0; // m/s^2
    std::string source; // "the calibration in use (accelcald)", a path, ...
};

// One orientation scored: |A| - g of its mean, m/s^2.
struct ScoredOrientation {
    size_t index = 0; // 1-based
    std::string label;
    Vec3 reading = Vec3::Zero(); // corrected mean, m/s^2
    double error = 0;
    size_t samples = 0;
    size_t dropped = 0;     // samples that cannot be the sensor's (pose_samples.h)
    std::string droppedWhy; // how many of each kind
};

struct CheckSummary {
    double rms = 0, worst = 0; // m/s^2
    size_t worstIndex = 0;
};

CheckSummary summarise(const std::vector<ScoredOrientation>& scored);

// The line a person reads for one orientation, and for the summary.
std::string formatOrientation(const ScoredOrientation& scored);
std::vector<std::string> formatSummary(const std::vector<ScoredOrientation>& scored,
                                       std::optional<double> maxMg);

// {"status", "calibration": {S, O, g, scale, source}, "g", "orientations": [...],
//  "rms_mg", "worst_mg", "max_mg", "passed"}
nlohmann::json checkToJson(const CheckCalibration& calibration,
                           const std::vector<ScoredOrientation>& scored,
                           std::optional<double> maxMg);

} // namespace accel::cli
