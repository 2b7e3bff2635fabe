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

std::vector<std::string> formatThermalFit(const ThermalFit& fit, size_t intervals,
                                          const ThermalQuantity& q) {
    const ThermalDrift& d = fit.drift;
    const bool gyro = q.unit != kAccelOffsetQuantity.unit;
    const int digits = q.digits + 2; // mg: 0.001; deg/s: 0.0001
    auto in = [&](double si) { return si / q.perUnit; };
    std::vector<std::string> lines;
    lines.push_back(fmt::format("{} fitted from {} intervals over {:.1f} degC "
                                "({:.1f} to {:.1f} degC), calibration at {:.1f} degC:",
                                gyro ? "The gyro's bias drift" : "Thermal drift", intervals,
                                fit.spanC, d.minC, d.maxC, d.referenceC));
    for (int a = 0; a < 3; ++a) {
        std::string model =
            fmt::format("{:+.{}f} {}/degC", in(d.coefficients[a][0]), digits, q.unit);
        if (d.degree[a] == 2)
            model +=
                fmt::format(" {:+.{}f} {}/degC^2", in(d.coefficients[a][1]), digits + 1, q.unit);
        lines.push_back(fmt::format("  {}: {:<9} {:<34} held out {:6.{}f} -> {:6.{}f} {} RMS",
                                    kAxisName[a], d.degree[a] == 2 ? "quadratic" : "linear", model,
                                    in(fit.heldOutUncompensated[a]), digits,
                                    in(fit.heldOutCompensated[a]), digits, q.unit));
    }
    lines.push_back(fmt::format("On the parts of the recording each fit did not see, the "
                                "{} drift leaves {:.{}f} {} (worst axis) of the {:.{}f} {} "
                                "without compensation.",
                                q.what, in(fit.heldOutCompensated.maxCoeff()), digits, q.unit,
                                in(fit.heldOutUncompensated.maxCoeff()), digits, q.unit));
    const Vec3 largest = d.largestCorrection();
    lines.push_back(fmt::format("Largest correction applied: {:.{}f}, {:.{}f}, {:.{}f} {} (x, y, "
                                "z), held beyond {:.1f} to {:.1f} degC; {}.",
                                in(largest[0]), q.digits + 1, in(largest[1]), q.digits + 1,
                                in(largest[2]), q.digits + 1, q.unit, d.minC, d.maxC,
                                fit.tied ? "tied by the recording at the calibration's temperature"
                                         : "not tied at the calibration's temperature"));
    for (const std::string& warning : fit.warnings)
        lines.push_back("  Warning: " + warning);
    return lines;
}

nlohmann::json thermalFitToJson(const ThermalFit& fit, size_t intervals, const ThermalQuantity& q) {
    const ThermalDrift& d = fit.drift;
    const Vec3 largest = d.largestCorrection();
    // Keys name their unit: _mg for the accelerometer, _deg_s for the gyro.
    const std::string unit = q.unit == kAccelOffsetQuantity.unit ? "mg" : "deg_s";
    auto in = [&](double si) { return si / q.perUnit; };
    nlohmann::json axes = nlohmann::json::array();
    for (int a = 0; a < 3; ++a)
        axes.push_back({{"axis", kAxisName[a]},
                        {"degree", d.degree[a]},
                        {"c1", d.coefficients[a][0]},
                        {"c2", d.coefficients[a][1]},
                        {"c1_" + unit + "_per_c", in(d.coefficients[a][0])},
                        {"c2_" + unit + "_per_c2", in(d.coefficients[a][1])},
                        {"held_out_before_" + unit, in(fit.heldOutUncompensated[a])},
                        {"held_out_after_" + unit, in(fit.heldOutCompensated[a])}});
    return {{"drift",
             {{"reference_c", d.referenceC},
              {"min_c", d.minC},
              {"max_c", d.maxC},
              {"axes", std::move(axes)}}},
            {"intervals", intervals},
            {"span_c", fit.spanC},
            {"bins", fit.bins},
            {"held_out_before_" + unit, in(fit.heldOutUncompensated.maxCoeff())},
            {"held_out_after_" + unit, in(fit.heldOutCompensated.maxCoeff())},
            {"tied", fit.tied},
            {"recorded_min_c", fit.recordedLowC},
            {"recorded_max_c", fit.recordedHighC},
            {"largest_correction_" + unit, {in(largest[0]), in(largest[1]), in(largest[2])}},
            {"warnings", fit.warnings}};
}

GyroThermalOutcome fitGyroThermal(std::span<const ThermalSample> gyro, double referenceC,
                                  ThermalFitOptions options) {
    GyroThermalOutcome outcome;
    if (gyro.empty())
        return outcome;
    outcome.recorded = true;
    options.sensor = ThermalSensor::Gyroscope;
    auto fit = fitThermalDrift(gyro, referenceC, options);
    if (fit)
        outcome.fit = std::move(*fit);
    else
        outcome.refused = fit.error().message;
    return outcome;
}

std::vector<std::string> formatGyroThermal(const GyroThermalOutcome& gyro, size_t intervals) {
    if (!gyro.recorded)
        return {"The recording has no gyro (accelcal-thermal/1, or a board without one): the "
                "gyro's bias is not compensated for temperature."};
    if (!gyro.fit)
        return {"The gyro's bias is not compensated for temperature: " + gyro.refused + "."};
    return formatThermalFit(*gyro.fit, intervals, kGyroBiasQuantity);
}

nlohmann::json gyroThermalToJson(const GyroThermalOutcome& gyro, size_t intervals) {
    if (!gyro.recorded)
        return nullptr;
    if (!gyro.fit)
        return {{"status", "rejected"}, {"reason", gyro.refused}};
    nlohmann::json out = thermalFitToJson(*gyro.fit, intervals, kGyroBiasQuantity);
    out["status"] = "ok";
    return out;
}

} // namespace accel::cli
