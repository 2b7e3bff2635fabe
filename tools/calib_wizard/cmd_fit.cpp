// SPDX-License-Identifier: LGPL-2.1-or-later
#include <fmt/format.h>

#include "capture/calibrate.h"
#include "capture/capture.h"
#include "commands.h"
#include "error_chart.h"
#include "output.h"
#include "summary.h"

namespace accel::cli {

/*
 * The offline fit: the same pipeline the daemon runs (screening, design
 * check, fit, plausibility), on a file, with no daemon.
 */
Outcome<void> fitCommand(const Options& options) {
    Result<Capture> capture =
        options.fit.means ? loadMeansFile(options.fit.file) : loadCaptureFile(options.fit.file);
    if (!capture) {
        if (options.json)
            printJson({{"status", "error"}, {"reason", capture.error().message}});
        return failure(ExitCode::BadInput, capture.error().message);
    }

    CalibrateOptions calibrateOptions;
    calibrateOptions.gravity = options.fit.gravity;
    calibrateOptions.scale = options.fit.scale;
    calibrateOptions.countOffset = options.fit.countOffset;
    if (options.fit.units)
        calibrateOptions.units = parseCaptureUnits(*options.fit.units);
    auto outcome = calibrate(*capture, calibrateOptions);
    if (!outcome) {
        nlohmann::json rejected = failureToJson(outcome.error());
        if (!options.json) {
            printLines(formatRejection(rejected));
            return failure(ExitCode::Failed, ""); // already said, on stdout
        }
        printJson(rejected);
        return failure(ExitCode::Failed, "Calibration rejected: " + outcome.error().reason);
    }

    nlohmann::json report = reportToJson(*outcome);
    if (options.json)
        printJson(report);
    else
        printLines(formatReport(report, InUse{}));
    printErrorChart(options, "|a| - g per pose after the fit", chartBars(report));
    return {};
}

} // namespace accel::cli
