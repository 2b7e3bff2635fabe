// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/thermal_report.h"

#include <cmath>

#include <fmt/format.h>

#include "base/units.h"
#include "fit/gravity.h"
#include "views/progress_bar.h"

namespace accel::cli {

namespace {

// Below this the temperature is steady as far as the span is concerned:
// 10 degC more would take over 16 hours.
constexpr double kSteadyCPerMinute = 0.01;

std::string formatDuration(double seconds) {
    if (seconds < 90)
        return fmt::format("{:.0f} s", std::max(1.0, seconds));
    if (seconds < 90 * 60)
        return fmt::format("{:.0f} min", seconds / 60);
    return fmt::format("{:.1f} h", seconds / 3600);
}

} // namespace

std::optional<double> thermalSecondsLeft(const ThermalProgress& p) {
    if (p.highC - p.lowC >= p.wantedC)
        return 0.0;
    if (!p.ratePerMinute || std::abs(*p.ratePerMinute) < kSteadyCPerMinute)
        return std::nullopt;
    const double rate = *p.ratePerMinute / 60;
    const double target = rate > 0 ? p.lowC + p.wantedC : p.highC - p.wantedC;
    return std::max(0.0, (target - p.temperatureC) / rate);
}

std::string formatThermalProgress(const ThermalProgress& p) {
    const double span = p.highC - p.lowC;
    std::string line = fmt::format("{:.2f} degC, span {:.2f} of {:g} degC {}", p.temperatureC, span,
                                   p.wantedC, progressBar(span / p.wantedC, 20));
    if (!p.ratePerMinute) {
        line += ", rate: measuring";
    } else {
        line += fmt::format(", {:+.2f} degC/min", *p.ratePerMinute);
        if (const auto left = thermalSecondsLeft(p); left && *left > 0)
            line += ", about " + formatDuration(*left) + " left";
        else if (!left)
            line += ", steady: warm or cool the board for the span to grow";
    }
    line += fmt::format("; {} interval{}", p.intervals, p.intervals == 1 ? "" : "s");
    if (p.discarded > 0)
        line += fmt::format(", {} discarded (motion)", p.discarded);
    return line;
}

double worstHeldOutMg(const Vec3& perAxis) {
    return toMilliG(perAxis.maxCoeff());
}

std::vector<std::string> formatThermalFit(const ThermalFit& fit, size_t intervals) {
    const ThermalDrift& d = fit.drift;
    std::vector<std::string> lines;
    lines.push_back(fmt::format("Thermal drift fitted from {} intervals over {:.1f} degC "
                                "({:.1f} to {:.1f} degC), calibration at {:.1f} degC:",
                                intervals, fit.spanC, d.minC, d.maxC, d.referenceC));
    for (int a = 0; a < 3; ++a) {
        std::string model = fmt::format("{:+.3f} mg/degC", toMilliG(d.coefficients[a][0]));
        if (d.degree[a] == 2)
            model += fmt::format(" {:+.4f} mg/degC^2", toMilliG(d.coefficients[a][1]));
        lines.push_back(fmt::format("  {}: {:<9} {:<34} held out {:6.3f} -> {:6.3f} mg RMS",
                                    kAxisName[a], d.degree[a] == 2 ? "quadratic" : "linear", model,
                                    toMilliG(fit.heldOutUncompensated[a]),
                                    toMilliG(fit.heldOutCompensated[a])));
    }
    lines.push_back(fmt::format("On the parts of the recording each fit did not see, the "
                                "offset drift leaves {:.3f} mg (worst axis) of the {:.3f} mg "
                                "without compensation.",
                                worstHeldOutMg(fit.heldOutCompensated),
                                worstHeldOutMg(fit.heldOutUncompensated)));
    const Vec3 largest = d.largestCorrection();
    lines.push_back(fmt::format("Largest correction applied: {:.2f}, {:.2f}, {:.2f} mg (x, y, z), "
                                "held beyond {:.1f} to {:.1f} degC; {}.",
                                toMilliG(largest[0]), toMilliG(largest[1]), toMilliG(largest[2]),
                                d.minC, d.maxC,
                                fit.tied ? "tied by the recording at the calibration's temperature"
                                         : "not tied at the calibration's temperature"));
    for (const std::string& warning : fit.warnings)
        lines.push_back("  Warning: " + warning);
    return lines;
}

nlohmann::json thermalFitToJson(const ThermalFit& fit, size_t intervals) {
    const ThermalDrift& d = fit.drift;
    const Vec3 largest = d.largestCorrection();
    nlohmann::json axes = nlohmann::json::array();
    for (int a = 0; a < 3; ++a)
        axes.push_back({{"axis", kAxisName[a]},
                        {"degree", d.degree[a]},
                        {"c1", d.coefficients[a][0]},
                        {"c2", d.coefficients[a][1]},
                        {"c1_mg_per_c", toMilliG(d.coefficients[a][0])},
                        {"c2_mg_per_c2", toMilliG(d.coefficients[a][1])},
                        {"held_out_before_mg", toMilliG(fit.heldOutUncompensated[a])},
                        {"held_out_after_mg", toMilliG(fit.heldOutCompensated[a])}});
    return {{"drift",
             {{"reference_c", d.referenceC},
              {"min_c", d.minC},
              {"max_c", d.maxC},
              {"axes", std::move(axes)}}},
            {"intervals", intervals},
            {"span_c", fit.spanC},
            {"bins", fit.bins},
            {"held_out_before_mg", worstHeldOutMg(fit.heldOutUncompensated)},
            {"held_out_after_mg", worstHeldOutMg(fit.heldOutCompensated)},
            {"tied", fit.tied},
            {"recorded_min_c", fit.recordedLowC},
            {"recorded_max_c", fit.recordedHighC},
            {"largest_correction_mg",
             {toMilliG(largest[0]), toMilliG(largest[1]), toMilliG(largest[2])}},
            {"warnings", fit.warnings}};
}

} // namespace accel::cli
