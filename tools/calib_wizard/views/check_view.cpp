// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/check_view.h"

#include <cmath>

#include <fmt/format.h>

#include "base/units.h"
#include "views/calibration_view.h"

namespace accel::cli {

CheckSummary summarise(const std::vector<ScoredOrientation>& scored) {
    CheckSummary summary;
    double squares = 0;
    for (const ScoredOrientation& s : scored) {
        squares += s.error * s.error;
        if (std::abs(s.error) >= summary.worst) {
            summary.worst = std::abs(s.error);
            summary.worstIndex = s.index;
        }
    }
    if (!scored.empty())
        summary.rms = std::sqrt(squares / static_cast<double>(scored.size()));
    return summary;
}

std::string formatOrientation(const ScoredOrientation& s) {
    return fmt::format("  {:>3} {:<28} |a| - g = {:+8.3f} mg  ({} samples)", s.index, s.label,
                       toMilliG(s.error), s.samples);
}

std::vector<std::string> formatSummary(const std::vector<ScoredOrientation>& scored,
                                       std::optional<double> maxMg) {
    std::vector<std::string> lines;
    if (scored.empty()) {
        lines.push_back("No orientation scored.");
        return lines;
    }
    const CheckSummary summary = summarise(scored);
    lines.push_back(fmt::format("{} orientation{}: {:.3f} mg RMS, worst {:.3f} mg (#{})",
                                scored.size(), scored.size() == 1 ? "" : "s", toMilliG(summary.rms),
                                toMilliG(summary.worst), summary.worstIndex));
    if (maxMg)
        lines.push_back(toMilliG(summary.worst) <= *maxMg
                            ? fmt::format("PASS: every orientation within {:g} mg", *maxMg)
                            : fmt::format("FAIL: worst {:.3f} mg is above {:g} mg",
                                          toMilliG(summary.worst), *maxMg));
    return lines;
}

nlohmann::json checkToJson(const CheckCalibration& calibration,
                           const std::vector<ScoredOrientation>& scored,
                           std::optional<double> maxMg) {
    const CheckSummary summary = summarise(scored);
    nlohmann::json orientations = nlohmann::json::array();
    for (const ScoredOrientation& s : scored) {
        nlohmann::json orientation{{"index", s.index},
                                   {"label", s.label},
                                   {"a", {s.reading[0], s.reading[1], s.reading[2]}},
                                   {"error_mg", toMilliG(s.error)},
                                   {"samples", s.samples}};
        if (s.dropped > 0) {
            orientation["dropped"] = s.dropped;
            orientation["dropped_why"] = s.droppedWhy;
        }
        orientations.push_back(std::move(orientation));
    }
    const bool passed = !scored.empty() && (!maxMg || toMilliG(summary.worst) <= *maxMg);
    nlohmann::json checked =
        calibrationFields(calibration.model, calibration.gravity, calibration.scale);
    checked["source"] = calibration.source;
    nlohmann::json out{{"status", passed ? "ok" : "failed"},
                       {"calibration", std::move(checked)},
                       {"g", calibration.gravity},
                       {"orientations", std::move(orientations)},
                       {"count", scored.size()},
                       {"rms_mg", toMilliG(summary.rms)},
                       {"worst_mg", toMilliG(summary.worst)},
                       {"passed", passed}};
    setIfPresent(out, "max_mg", maxMg);
    return out;
}

} // namespace accel::cli
