// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cstdio>

#include <fmt/format.h>

#include "api.h"
#include "clients/bus_client.h"
#include "commands/calibration_export.h"
#include "commands/commands.h"
#include "views/calibration_view.h"
#include "views/output.h"

namespace accel::cli {

Outcome<void> showCommand(const Options& options) {
    auto properties = readProperties(options.bus, {api::kSensorInterface});
    if (!properties)
        return std::unexpected(properties.error());
    const nlohmann::json& s = (*properties)[api::kSensorInterface];

    const CalibrationSummary calibration = calibrationFromSensor(s);
    const std::optional<ExportFormat> format = parseExportFormat(options.showFormat);
    if (options.json || format == ExportFormat::Json) {
        printJson(calibrationToJson(calibration));
        return {};
    }
    if (format) {
        if (!calibration.calibrated || !calibration.model)
            return failure(ExitCode::Failed,
                           "No calibration in use: nothing to export. Run 'calib-wizard run', or "
                           "'calib-wizard restore ID' for one from the history.");
        const ExportedCalibration exported = exportCalibration(*format, calibration);
        printText(exported.text);
        if (!exported.caveatsInText)
            for (const std::string& caveat : exported.caveats)
                std::fprintf(stderr, "calib-wizard: caveat: %s.\n", escapeControl(caveat).c_str());
        return {};
    }
    const bool calibrated = calibration.calibrated;
    const auto& model = calibration.model;
    const uint64_t at = calibration.createdAtUs;

    std::vector<std::string> lines;
    if (!calibrated) {
        lines.push_back("No calibration in use: readings are raw counts x scale.");
        lines.push_back("Run 'calib-wizard run' to calibrate.");
    } else {
        lines.push_back(fmt::format("Calibration in use for {} since {}",
                                    field<std::string>(s, "Device", "?"), formatTimestampUs(at)));
        if (std::string id = field<std::string>(s, "CalibrationId", ""); !id.empty())
            lines.push_back("  id " + id);
        if (model)
            for (const std::string& line : formatModel(*model))
                lines.push_back(line);
        lines.push_back(fmt::format("  g = {:.5f} m/s^2, scale {:.9g} m/s^2 per count",
                                    field<double>(s, "Gravity", 0), field<double>(s, "Scale", 0)));
        lines.push_back("  A = S (V - O), V = counts x scale");
    }
    if (std::string error = field<std::string>(s, "CalibrationError", ""); !error.empty())
        lines.push_back("The stored calibration file was ignored: " + error);
    printLines(lines);
    return {};
}

} // namespace accel::cli
