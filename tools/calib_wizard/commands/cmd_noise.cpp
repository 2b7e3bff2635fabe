// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "base/text_escape.h"
#include "base/units.h"
#include "capture/noise_recording.h"
#include "capture/recording.h"
#include "commands/commands.h"
#include "views/output.h"

namespace accel::cli {
namespace {

std::string boundMark(const nlohmann::json& axis) {
    return axis.at("bias_instability_bound").get<bool>() ? " (at most: the recording ends first)"
                                                         : "";
}

// One sensor's block of the noise table: the heading, a row per axis (its
// white noise in the table's unit and as a density, the bias instability
// and where it lies) and the datasheet's white noise.  The densities are
// the members white_noise_<unit> (per axis) and datasheet_<unit>.
struct NoiseRows {
    const char* heading;
    const char* axisRow;
    const char* datasheetRow;
    std::string_view densityUnit;
};

constexpr NoiseRows kGyroNoiseRows{
    "  gyroscope      angle random walk               bias instability",
    "    {}            {:7.3f} deg/sqrt(h) ({:.4f} deg/s/sqrt(Hz))  {:7.2f} deg/h at {:.3g} s{}",
    "    datasheet    {:7.3f} deg/sqrt(h) ({:.4f} deg/s/sqrt(Hz))  not specified",
    "deg_s_per_sqrt_hz"};
constexpr NoiseRows kAccelNoiseRows{
    "  accelerometer  velocity random walk            bias instability",
    "    {}            {:7.4f} m/s/sqrt(h) ({:.0f} ug/sqrt(Hz))      {:7.1f} ug at {:.3g} s{}",
    "    datasheet    {:7.4f} m/s/sqrt(h) ({:.0f} ug/sqrt(Hz))      not specified",
    "ug_per_sqrt_hz"};

void appendNoiseRows(std::vector<std::string>& lines, const nlohmann::json& sensor,
                     const NoiseRows& rows) {
    const std::string densityKey = "white_noise_" + std::string(rows.densityUnit);
    lines.push_back(rows.heading);
    for (size_t a = 0; a < 3; ++a) {
        const auto& axis = sensor.at("axes").at(a);
        lines.push_back(fmt::format(
            fmt::runtime(rows.axisRow), kAxisName[a], axis.at("white_noise").get<double>(),
            axis.at(densityKey).get<double>(), axis.at("bias_instability").get<double>(),
            axis.at("bias_instability_tau_s").get<double>(), boundMark(axis)));
    }
    lines.push_back(fmt::format(
        fmt::runtime(rows.datasheetRow), sensor.at("datasheet_white_noise").get<double>(),
        sensor.at("datasheet_" + std::string(rows.densityUnit)).get<double>()));
}

std::vector<std::string> formatNoise(const nlohmann::json& r) {
    std::vector<std::string> lines;
    const auto& still = r.at("still_s");
    lines.push_back(fmt::format("Noise at rest, {:.1f}-{:.1f} s of {:.1f} s at {:.4g} Hz "
                                "(Allan deviation, IEEE Std 952):",
                                still.at(0).get<double>(), still.at(1).get<double>(),
                                r.at("recording_s").get<double>(), r.at("rate_hz").get<double>()));
    if (r.contains("gyro"))
        appendNoiseRows(lines, r["gyro"], kGyroNoiseRows);
    appendNoiseRows(lines, r.at("accel"), kAccelNoiseRows);
    for (const auto& w : r.at("warnings"))
        lines.push_back("  warning: " + escapeControl(w.get<std::string>()));
    if (r.contains("gyro"))
        for (const auto& w : r["gyro"].at("warnings"))
            lines.push_back("  warning: " + escapeControl(w.get<std::string>()));
    return lines;
}

} // namespace

/*
 * The noise figures of a still recording: no daemon, no fit.
 */
Outcome<void> noiseCommand(const Options& options) {
    auto recording = loadRecordingFile(options.fit.file, options.fit.gyroFile);
    if (!recording)
        return offlineFailure(options, ExitCode::BadInput, recording.error().message);
    NoiseOptions noiseOptions;
    noiseOptions.accelScale = options.fit.scale;
    noiseOptions.accelCountOffset = options.fit.countOffset;
    if (options.fit.gyroUnits)
        noiseOptions.gyro.units = parseGyroUnits(*options.fit.gyroUnits);
    noiseOptions.gyro.scale = options.fit.gyroScale;
    auto report = noiseFromRecording(*recording, noiseOptions);
    if (!report)
        return offlineFailure(options, ExitCode::Failed, report.error().message);
    const nlohmann::json json = noiseReportToJson(*report);
    if (options.json)
        printJson(json);
    else
        printLines(formatNoise(json));
    return {};
}

} // namespace accel::cli
