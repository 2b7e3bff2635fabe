// SPDX-License-Identifier: LGPL-2.1-or-later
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

std::vector<std::string> formatNoise(const nlohmann::json& r) {
    std::vector<std::string> lines;
    const auto& still = r.at("still_s");
    lines.push_back(fmt::format("Noise at rest, {:.1f}-{:.1f} s of {:.1f} s at {:.4g} Hz "
                                "(Allan deviation, IEEE Std 952):",
                                still.at(0).get<double>(), still.at(1).get<double>(),
                                r.at("recording_s").get<double>(), r.at("rate_hz").get<double>()));
    if (r.contains("gyro")) {
        const auto& gyro = r["gyro"];
        lines.push_back("  gyroscope      angle random walk               bias instability");
        for (size_t a = 0; a < 3; ++a) {
            const auto& axis = gyro.at("axes").at(a);
            lines.push_back(fmt::format(
                "    {}            {:7.3f} deg/sqrt(h) ({:.4f} deg/s/sqrt(Hz))  {:7.2f} deg/h at "
                "{:.3g} s{}",
                kAxisName[a], axis.at("white_noise").get<double>(),
                axis.at("white_noise_deg_s_per_sqrt_hz").get<double>(),
                axis.at("bias_instability").get<double>(),
                axis.at("bias_instability_tau_s").get<double>(), boundMark(axis)));
        }
        lines.push_back(fmt::format("    datasheet    {:7.3f} deg/sqrt(h) ({:.4f} deg/s/sqrt(Hz))  "
                                    "not specified",
                                    gyro.at("datasheet_white_noise").get<double>(),
                                    gyro.at("datasheet_deg_s_per_sqrt_hz").get<double>()));
    }
    const auto& accel = r.at("accel");
    lines.push_back("  accelerometer  velocity random walk            bias instability");
    for (size_t a = 0; a < 3; ++a) {
        const auto& axis = accel.at("axes").at(a);
        lines.push_back(fmt::format(
            "    {}            {:7.4f} m/s/sqrt(h) ({:.0f} ug/sqrt(Hz))      {:7.1f} ug at {:.3g} "
            "s{}",
            kAxisName[a], axis.at("white_noise").get<double>(),
            axis.at("white_noise_ug_per_sqrt_hz").get<double>(),
            axis.at("bias_instability").get<double>(),
            axis.at("bias_instability_tau_s").get<double>(), boundMark(axis)));
    }
    lines.push_back(fmt::format("    datasheet    {:7.4f} m/s/sqrt(h) ({:.0f} ug/sqrt(Hz))      "
                                "not specified",
                                accel.at("datasheet_white_noise").get<double>(),
                                accel.at("datasheet_ug_per_sqrt_hz").get<double>()));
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
    if (!recording) {
        if (options.json)
            printJson({{"status", "error"}, {"reason", recording.error().message}});
        return failure(ExitCode::BadInput, recording.error().message);
    }
    NoiseOptions noiseOptions;
    noiseOptions.accelScale = options.fit.scale;
    noiseOptions.accelCountOffset = options.fit.countOffset;
    if (options.fit.gyroUnits)
        noiseOptions.gyro.units = parseGyroUnits(*options.fit.gyroUnits);
    noiseOptions.gyro.scale = options.fit.gyroScale;
    auto report = noiseFromRecording(*recording, noiseOptions);
    if (!report) {
        if (options.json)
            printJson({{"status", "error"}, {"reason", report.error().message}});
        return failure(ExitCode::Failed, report.error().message);
    }
    const nlohmann::json json = noiseReportToJson(*report);
    if (options.json)
        printJson(json);
    else
        printLines(formatNoise(json));
    return {};
}

} // namespace accel::cli
