// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * calib-wizard thermal --fit FILE: the thermal fit offline, with no daemon,
 * as `fit` is for a capture.  The same fit (fitThermalDrift, bounded by the
 * evidence and the datasheet envelope), the same report and JSON as the
 * online command, and PX4's temperature-compensation parameters.
 */
#include <cmath>

#include <fmt/format.h>

#include "capture/capture.h"
#include "commands/calibration_export.h"
#include "commands/commands.h"
#include "commands/thermal_table.h"
#include "views/output.h"
#include "views/thermal_report.h"

namespace accel::cli {

namespace {

// The calibration a model is made for: --reference-temperature and
// --scale, else --calibration's temperature_c and scale.
struct OfflineTarget {
    double referenceC = NAN;
    std::optional<double> scale;
};

Outcome<OfflineTarget> offlineTarget(const ThermalOptions& options) {
    OfflineTarget target;
    target.scale = options.scale;
    if (options.calibration) {
        auto text = readCaptureFile(*options.calibration);
        if (!text)
            return failure(ExitCode::BadInput, text.error().message);
        const auto json = nlohmann::json::parse(*text, nullptr, false);
        if (!json.is_object())
            return failure(ExitCode::BadInput, *options.calibration +
                                                   ": not a calibration (fit --json or show "
                                                   "--json output)");
        target.referenceC = field<double>(json, "temperature_c", NAN);
        if (!target.scale && field<double>(json, "scale", 0) > 0)
            target.scale = field<double>(json, "scale", 0);
    }
    if (options.referenceC)
        target.referenceC = *options.referenceC;
    if (!std::isfinite(target.referenceC) || target.referenceC < kDieTemperatureMinC ||
        target.referenceC > kDieTemperatureMaxC)
        return failure(ExitCode::BadInput,
                       "The calibration's temperature is unknown: give --reference-temperature "
                       "C, or --calibration F (fit --json or show --json output with "
                       "temperature_c)");
    return target;
}

} // namespace

Outcome<void> thermalFitOffline(const Options& options) {
    const ThermalOptions& opts = options.thermal;
    auto target = offlineTarget(opts);
    if (!target)
        return std::unexpected(target.error());
    ThermalInputOptions inputOptions;
    if (opts.units)
        inputOptions.units = parseCaptureUnits(*opts.units);
    inputOptions.scale = target->scale;
    inputOptions.countOffset = opts.countOffset;
    auto input = loadThermalInput(*opts.fitFile, inputOptions);
    if (!input) {
        if (options.json)
            printJson({{"status", "error"}, {"reason", input.error().message}});
        return std::unexpected(input.error());
    }

    ThermalFitOptions fitOptions;
    fitOptions.minSpanC = opts.minSpanC;
    if (!input->device.empty())
        fitOptions.device = input->device;
    auto fit = fitThermalDrift(input->samples, target->referenceC, fitOptions);
    if (!fit) {
        if (options.json)
            printJson({{"status", "rejected"}, {"reason", fit.error().message}});
        return failure(ExitCode::Failed,
                       fmt::format("Cannot fit the thermal drift: {}", fit.error().message));
    }

    // The gyro's b(T), when the recording has the gyro (accelcal-thermal/2).
    const GyroThermalOutcome gyro =
        fitGyroThermal(input->gyroSamples, target->referenceC, fitOptions);

    if (opts.exportFormat) {
        const ExportedCalibration exported = exportPx4Thermal(fit->drift);
        printText(exported.text);
        return {};
    }
    if (options.json) {
        nlohmann::json out = thermalFitToJson(*fit, input->rows);
        out["status"] = "ok";
        out["applied"] = false;
        out["source"] = *opts.fitFile;
        out["format"] = input->format;
        out["units"] = captureUnitsName(input->units);
        out["dropped_rows"] = input->malformed + input->outOfRange;
        out["notes"] = input->notes;
        out["px4"] = px4ThermalParameters(fit->drift);
        out["gyro"] = gyroThermalToJson(gyro, input->rows);
        printJson(out);
        return {};
    }
    printLines(formatThermalFit(*fit, input->rows));
    if (gyro.recorded)
        printLines(formatGyroThermal(gyro, input->rows));
    for (const std::string& note : input->notes)
        printLine("  Note: " + note);
    printLine("Offline: nothing stored ('calib-wizard thermal --fit FILE --format px4' prints "
              "PX4's parameters).");
    return {};
}

} // namespace accel::cli
