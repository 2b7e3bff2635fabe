// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/summary.h"

#include <fmt/format.h>

#include "fit/gravity.h"
#include "views/calibration_view.h"

namespace accel::cli {

namespace {

// On fit/design.h's scale (everything normalised by g) the paper's nine-pose
// design with 45-degree tilts measures about 3.6; nine random poses have a
// median of about 56, and their fits land anywhere.
constexpr double kGoodConditioning = 30;
constexpr double kPoorConditioning = 100;

double number(const nlohmann::json& object, const char* key, double fallback = 0) {
    auto it = object.find(key);
    return it != object.end() && it->is_number() ? it->get<double>() : fallback;
}

bool has(const nlohmann::json& object, const char* key) {
    auto it = object.find(key);
    return it != object.end() && it->is_number();
}

size_t poseCount(const nlohmann::json& report) {
    auto it = report.find("poses");
    return it != report.end() && it->is_array() ? it->size() : 0;
}

// A line a rejected pose of a report or failure: prefix, its number, its
// label and why.
void appendRejections(std::vector<std::string>& lines, const nlohmann::json& from,
                      const char* prefix) {
    if (auto it = from.find("rejections"); it != from.end() && it->is_array())
        for (const auto& r : *it)
            lines.push_back(fmt::format("{} {} ({}): {}", prefix, r.value("pose", 0),
                                        r.value("label", std::string()),
                                        r.value("reason", std::string())));
}

} // namespace

std::vector<std::string> formatReport(const nlohmann::json& report,
                                      const std::optional<InUse>& inUse) {
    std::vector<std::string> lines;
    size_t poses = poseCount(report);
    double gravity = number(report, "g", kStandardGravity);
    std::string source = report.value("g_source", std::string());
    const size_t repeats = static_cast<size_t>(number(report, "repeats"));
    lines.push_back(fmt::format(
        "Calibration from {} poses{}, local g = {:.5f} m/s^2{}", poses,
        repeats > 0 ? fmt::format(" ({} distinct orientations)", poses - repeats) : std::string(),
        gravity, source.empty() ? "" : " (" + source + ")"));

    auto model = modelFromJson(report);
    if (model)
        for (const std::string& line : formatModel(*model))
            lines.push_back(line);

    bool converged = report.value("converged", true);
    const int iterations = static_cast<int>(number(report, "iterations"));
    lines.push_back(fmt::format("  Fit: {} after {} iteration{}; residual at the calibration "
                                "poses {} RMS{}",
                                converged ? "converged" : "NOT converged", iterations,
                                iterations == 1 ? "" : "s",
                                formatMilliG(number(report, "residual_rms")),
                                poses <= 9 ? " (zero by construction with nine poses)" : ""));

    double conditioning = number(report, "conditioning");
    const char* verdict = conditioning <= kGoodConditioning   ? "good"
                          : conditioning <= kPoorConditioning ? "fair"
                                                              : "poor: add or spread out tilts";
    lines.push_back(fmt::format("  Design conditioning: {:.1f} ({}; the paper's nine poses: "
                                "about 3.6)",
                                conditioning, verdict));

    if (has(report, "loo_rms")) {
        lines.push_back(fmt::format("  Accuracy (leave-one-out over {} poses): {} RMS, {} max",
                                    poses, formatMilliG(number(report, "loo_rms")),
                                    has(report, "loo_max") ? formatMilliG(number(report, "loo_max"))
                                                           : std::string("?")));
        if (has(report, "loo_expected_rms"))
            lines.push_back(fmt::format("    expected at orientations it never saw: {} RMS",
                                        formatMilliG(number(report, "loo_expected_rms"))));
    } else if (repeats == 0) {
        lines.push_back("  Accuracy: not estimated. Nine poses cannot estimate their own "
                        "accuracy: the");
        lines.push_back("    nine-parameter fit passes through every pose. Use --poses 12 or 18 "
                        "for a");
        lines.push_back("    leave-one-out estimate.");
    } else {
        lines.push_back(fmt::format("  Accuracy: not estimated. {} poses but only {} distinct "
                                    "orientations: leaving one",
                                    poses, poses - repeats));
        lines.push_back("    orientation out leaves too few to fit. Add orientations (tilts) "
                        "for a leave-one-out estimate.");
    }
    if (repeats > 0) {
        lines.push_back(fmt::format("  Repeats: {} of the {} poses repeat an earlier orientation "
                                    "(kept: they average noise)",
                                    repeats, poses));
        if (has(report, "repeat_spread"))
            lines.push_back(fmt::format("    spread between repeats: {} RMS (how well the sensor "
                                        "repeats its offset)",
                                        formatMilliG(number(report, "repeat_spread"))));
    }

    if (has(report, "temperature_c") && has(report, "temperature_spread_c"))
        lines.push_back(
            fmt::format("  Temperature: {:.1f} degC, spread {:.2f} degC across the "
                        "poses (up to {} of warm-up drift)",
                        number(report, "temperature_c"), number(report, "temperature_spread_c"),
                        has(report, "thermal_bias") ? formatMilliG(number(report, "thermal_bias"))
                                                    : std::string("?")));

    if (has(report, "six_position_rms"))
        lines.push_back(fmt::format("  Six-position method (per-axis bias and scale): {} RMS at "
                                    "the poses it did not use",
                                    formatMilliG(number(report, "six_position_rms"))));

    if (inUse && model) {
        CalibrationChange change = compareModels(inUse->model, *model, gravity);
        lines.push_back(fmt::format("  Against {}: readings change by {} RMS, {} max",
                                    inUse->calibrated ? "the calibration in use"
                                                      : "raw readings (no calibration in use)",
                                    formatMilliG(change.rms), formatMilliG(change.max)));
    }
    lines.push_back("  Axes are the sensor's own, up to a small rotation: a static calibration "
                    "cannot");
    lines.push_back("    see how the chip is mounted on the board.");

    if (auto it = report.find("warnings"); it != report.end() && it->is_array())
        for (const auto& warning : *it)
            if (warning.is_string())
                lines.push_back("  Warning: " + warning.get<std::string>());
    appendRejections(lines, report, "  Dropped pose");
    return lines;
}

std::vector<std::string> formatRejection(const nlohmann::json& failure) {
    std::vector<std::string> lines;
    lines.push_back("Calibration rejected: " + failure.value("reason", std::string("unknown")));
    appendRejections(lines, failure, "  pose");
    return lines;
}

std::optional<nlohmann::json> changeToJson(const nlohmann::json& report, const InUse& inUse) {
    auto model = modelFromJson(report);
    if (!model)
        return std::nullopt;
    CalibrationChange change =
        compareModels(inUse.model, *model, number(report, "g", kStandardGravity));
    return nlohmann::json{{"against", inUse.calibrated ? "calibration" : "raw"},
                          {"rms_mg", change.rms / kMilliG},
                          {"max_mg", change.max / kMilliG}};
}

} // namespace accel::cli
