// SPDX-License-Identifier: LGPL-2.1-or-later
#include <optional>

#include <fmt/format.h>

#include "capture/calibrate.h"
#include "capture/capture.h"
#include "capture/gyro_recording.h"
#include "capture/recording.h"
#include "commands/commands.h"
#include "views/error_chart.h"
#include "views/gyro_summary.h"
#include "views/output.h"
#include "views/summary.h"

namespace accel::cli {

namespace {

/*
 * The gyroscope from the same recording, the accelerometer just fitted as
 * its reference: the rests are found as the accelerometer's poses were.
 */
Result<GyroRecordingResult> fitGyroscope(const Options& options, const Recording& recording,
                                         const CalibrationReport& accel) {
    GyroRecordingOptions gyroOptions;
    if (options.fit.gyroUnits)
        gyroOptions.units = parseGyroUnits(*options.fit.gyroUnits);
    gyroOptions.scale = options.fit.gyroScale;
    const auto rests =
        findStillIntervals(recording.counts, recording.rateHz, intervalOptionsFor(recording));
    return calibrateGyroFromRecording(
        recording, rests,
        [&](const Vec3& raw) {
            return Vec3(
                accel.fit.model.correct((raw - Vec3::Constant(accel.countOffset)) * accel.scale));
        },
        gyroOptions);
}

// The capture to fit; with the gyroscope asked for, from a recording read
// once (with its gyro file), which `recording` then holds.
Result<Capture> loadFitInput(const Options& options, bool gyro,
                             std::optional<Recording>& recording) {
    if (!gyro)
        return options.fit.means ? loadMeansFile(options.fit.file)
                                 : loadCaptureFile(options.fit.file);
    if (options.fit.means)
        return fail(ErrorKind::InvalidArgs,
                    "the gyroscope is fitted from a recording, not from a file of pose means");
    auto read = loadRecordingFile(options.fit.file, options.fit.gyroFile);
    if (!read)
        return std::unexpected(read.error());
    auto capture = captureFromRecording(*read, kMpu6050Scale2g, intervalOptionsFor(*read));
    if (!capture)
        return fail(capture.error(), options.fit.file);
    recording = std::move(*read);
    return capture;
}

} // namespace

std::unexpected<Failure> offlineFailure(const Options& options, ExitCode code,
                                        const std::string& reason) {
    if (options.json)
        printJson({{"status", "error"}, {"reason", reason}});
    return failure(code, reason);
}

/*
 * The offline fit: the same pipeline the daemon runs (screening, design
 * check, fit, plausibility), on a file, with no daemon.
 */
Outcome<void> fitCommand(const Options& options) {
    const bool gyro = options.fit.gyro || !options.fit.gyroFile.empty();
    std::optional<Recording> recording;
    Result<Capture> capture = loadFitInput(options, gyro, recording);
    if (!capture)
        return offlineFailure(options, ExitCode::BadInput, capture.error().message);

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
    if (recording) {
        auto fitted = fitGyroscope(options, *recording, *outcome);
        if (!fitted)
            return offlineFailure(options, ExitCode::BadInput, fitted.error().message);
        report["gyro"] = gyroResultToJson(*fitted);
    }
    if (options.json) {
        printJson(report);
    } else {
        printLines(formatReport(report, InUse{}));
        if (report.contains("gyro"))
            printLines(formatGyroReport(report["gyro"]));
    }
    printErrorChart(options.json, "|a| - g per pose after the fit", chartBars(report));
    return {};
}

} // namespace accel::cli
