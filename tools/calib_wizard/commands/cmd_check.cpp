// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cmath>
#include <deque>

#include <fmt/format.h>

#include "api.h"
#include "capture/calibrate.h"
#include "capture/capture.h"
#include "capture/screening.h"
#include "capture/still_detector.h"
#include "clients/bus_client.h"
#include "clients/readings_client.h"
#include "commands/commands.h"
#include "fit/gravity.h"
#include "views/calibration_view.h"
#include "views/check_view.h"
#include "views/error_chart.h"
#include "views/output.h"
#include "views/terminal.h"

namespace accel::cli {

namespace {

/*
 * --calibration F: the JSON of `fit --json` or `show --json` (S, O, g,
 * scale), so that a factory line can check the fit it just made.  The store
 * file itself is the daemon's (not on calib-wizard's public surface): the
 * calibration in use comes from accelcald.
 */
Outcome<CheckCalibration> calibrationFromFile(const std::string& path) {
    auto text = readCaptureFile(path);
    if (!text)
        return failure(ExitCode::BadInput, text.error().message);
    CheckCalibration out;
    out.source = path;
    const auto json = nlohmann::json::parse(*text, nullptr, false);
    const auto model = json.is_object() ? modelFromJson(json) : std::nullopt;
    if (!model)
        return failure(ExitCode::BadInput,
                       path + ": not a calibration (fit --json or show --json output: S and O)");
    out.model = *model;
    out.scale = field<double>(json, "scale", 0);
    out.gravity = field<double>(json, "g", 0);
    if (!isFinite(out.model) || !isSymmetricPositiveDefinite(out.model.S))
        return failure(ExitCode::BadInput, path + ": S is not symmetric positive definite");
    if (auto ok = Gravity::checkValue(out.gravity); !ok)
        return failure(ExitCode::BadInput, path + ": g: " + ok.error().message);
    return out;
}

// The calibration to check: --calibration F, else the one accelcald uses.
Outcome<CheckCalibration> calibrationInUse(const Options& options) {
    if (options.check.calibration)
        return calibrationFromFile(*options.check.calibration);
    auto properties = readProperties(options.bus, {api::kSensorInterface});
    if (!properties) {
        if (properties.error().code != ExitCode::Unreachable)
            return std::unexpected(properties.error());
        return failure(ExitCode::Unreachable,
                       properties.error().message +
                           "; to check a calibration without it, give --calibration F (the "
                           "output of fit --json or show --json)");
    }
    const nlohmann::json& s = (*properties)[api::kSensorInterface];
    if (!field<bool>(s, "Calibrated", false))
        return failure(ExitCode::Failed, "no calibration in use: run 'calib-wizard run', or give "
                                         "one with --calibration");
    auto model = modelFromArrays(jsonNumbers(s, "Matrix"), jsonNumbers(s, "Offset"));
    if (!model)
        return failure(ExitCode::Failed, "accelcald's Matrix and Offset are not a calibration");
    CheckCalibration out;
    out.model = *model;
    out.scale = field<double>(s, "Scale", 0);
    out.gravity = field<double>(s, "Gravity", 0);
    out.source = "the calibration in use (accelcald)";
    return out;
}

Outcome<void> finish(const Options& options, const CheckCalibration& calibration,
                     const std::vector<ScoredOrientation>& scored) {
    const CheckSummary summary = summarise(scored);
    const bool passed = !options.check.maxMg || toMilliG(summary.worst) <= *options.check.maxMg;
    if (options.json)
        printJson(checkToJson(calibration, scored, options.check.maxMg));
    else
        printLines(formatSummary(scored, options.check.maxMg));
    printErrorChart(options.json, "|a| - g per orientation", chartBars(scored));
    if (scored.empty())
        return failure(ExitCode::Failed, "no orientation could be scored");
    if (!passed)
        return failure(ExitCode::Failed, "");
    return {};
}

// check FILE: the still poses of a capture, recording or means file.
Outcome<void> checkFile(const Options& options, const CheckCalibration& calibration) {
    const CheckFileOptions& opts = options.check;
    Result<Capture> capture = opts.means ? loadMeansFile(*opts.file) : loadCaptureFile(*opts.file);
    if (!capture)
        return failure(ExitCode::BadInput, capture.error().message);

    CalibrateOptions values;
    values.units = opts.units ? parseCaptureUnits(*opts.units) : std::nullopt;
    values.countOffset = opts.countOffset;
    // A recording or means file has no scale of its own: the calibration's.
    values.scale = opts.scale ? opts.scale
                   : (capture->fromRecording || capture->meansOnly) && calibration.scale > 0
                       ? std::optional(calibration.scale)
                       : std::nullopt;
    std::vector<std::string> notes = capture->warnings;
    const auto resolved = resolveUnits(*capture, values, calibration.gravity, notes);
    if (!resolved)
        return failure(ExitCode::Failed, "Cannot check " + *opts.file + ": " + resolved.error());
    if (resolved->units == CaptureUnits::Counts && calibration.scale > 0 &&
        std::abs(resolved->scale / calibration.scale - 1) > 1e-6)
        notes.push_back(fmt::format("the file's scale {:.9g} differs from the calibration's "
                                    "{:.9g}: readings of another full-scale range",
                                    resolved->scale, calibration.scale));

    const ScreeningResult screening = screenCapture(*capture, ScreeningOptions{}, *resolved);
    std::vector<ScoredOrientation> scored;
    for (const ScreenedPose& pose : screening.accepted) {
        ScoredOrientation s;
        s.index = pose.pose;
        s.label = pose.label;
        s.reading = calibration.model.correct(pose.mean);
        s.error = s.reading.norm() - calibration.gravity;
        s.samples = pose.count;
        s.dropped = pose.dropped;
        s.droppedWhy = pose.droppedWhy;
        scored.push_back(std::move(s));
    }
    if (!options.json) {
        printLine(fmt::format("Checking {} against {} (g = {:.5f} m/s^2):", *opts.file,
                              calibration.source, calibration.gravity));
        for (const ScoredOrientation& s : scored)
            printLine(formatOrientation(s));
        for (const PoseRejection& r : screening.rejections)
            printLine(fmt::format("  pose {} ({}) not scored: {}", r.pose, r.label, r.reason));
        for (const std::string& note : notes)
            printLine("  Note: " + note);
        for (const std::string& warning : screening.warnings)
            printLine("  Note: " + warning);
        if (capture->meansOnly)
            printLine("  Note: pose means only: stillness could not be screened");
    }
    return finish(options, calibration, scored);
}

/*
 * check with no file: the person turns the board to any orientations; each
 * still period of --seconds is scored once, as it happens, from the
 * corrected readings on the socket.  Each rest counts once; the next one
 * (after motion, or a slide elsewhere: a new still run) counts afresh.
 */
Outcome<void> checkLive(const Options& options, const CheckCalibration& calibration) {
    std::string path;
    if (options.check.socketPath) {
        path = *options.check.socketPath;
    } else {
        auto bus = BusClient::connect(options.bus);
        if (!bus)
            return std::unexpected(bus.error());
        auto socket = (*bus)->stringProperty(api::kSensorInterface, "ReadingsSocket");
        if (!socket)
            return std::unexpected(socket.error());
        path = *socket;
    }
    auto client = ReadingsClient::connect(path);
    if (!client)
        return std::unexpected(client.error());

    if (!options.json)
        printLine(fmt::format("Turn the board to any orientation and hold it still for {:.0f} s; "
                              "each one is scored against {} (g = {:.5f} m/s^2). Ctrl-C ends.",
                              options.check.seconds, calibration.source, calibration.gravity));
    installInterruptHandler();
    StillDetector detector;
    std::deque<Vec3> readings; // from detector reading `first` on
    uint64_t first = 0;
    // The rest already scored (its first reading): each rest counts once,
    // and any new one (after motion or a slide) counts afresh.
    std::optional<uint64_t> scoredRun;
    std::vector<ScoredOrientation> scored;
    while (options.check.count == 0 || scored.size() < options.check.count) {
        auto read = client->readMessage(interrupted);
        if (!read)
            return std::unexpected(read.error());
        if (!*read)
            break;
        const ReadingsMessage& message = **read;
        if (message.kind == "HELLO" && !field<bool>(message.json, "calibrated", false))
            return failure(ExitCode::Failed, "accelcald is not calibrated: its readings are raw");
        if (message.kind != "ACCEL")
            continue;
        const Vec3 a(field<double>(message.json, "x", NAN), field<double>(message.json, "y", NAN),
                     field<double>(message.json, "z", NAN));
        if (!a.allFinite())
            continue;
        const auto verdict =
            detector.add(field<int64_t>(message.json, "t_ns", 0), {a[0], a[1], a[2]});
        readings.push_back(a);
        if (verdict == StillDetector::Verdict::Pending)
            continue;
        const uint64_t keep = detector.still()
                                  ? std::min(detector.runBegin(), detector.windowBegin())
                                  : detector.windowBegin();
        while (first < keep && !readings.empty()) {
            readings.pop_front();
            ++first;
        }
        if (!detector.still() || scoredRun == detector.runBegin() ||
            detector.stillSeconds() < options.check.seconds)
            continue;
        Vec3 sum = Vec3::Zero();
        for (uint64_t i = detector.runBegin(); i < detector.runEnd(); ++i)
            sum += readings[i - first];
        ScoredOrientation s;
        s.index = scored.size() + 1;
        s.samples = detector.runEnd() - detector.runBegin();
        s.reading = sum / static_cast<double>(s.samples);
        s.error = s.reading.norm() - calibration.gravity;
        const Vec3 d = s.reading.normalized();
        s.label = fmt::format("({:+.2f}, {:+.2f}, {:+.2f})", d[0], d[1], d[2]);
        if (!options.json)
            printLine(formatOrientation(s));
        scored.push_back(std::move(s));
        scoredRun = detector.runBegin();
    }
    return finish(options, calibration, scored);
}

} // namespace

Outcome<void> checkCommand(const Options& options) {
    auto calibration = calibrationInUse(options);
    if (!calibration)
        return std::unexpected(calibration.error());
    if (options.check.file)
        return checkFile(options, *calibration);
    return checkLive(options, *calibration);
}

} // namespace accel::cli
