// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * report --output FILE: the calibration as a picture (report_*.cpp draw it).
 * From accelcald (the calibration in use, its drift watch, history and gyro
 * bias) or, with --calibration, offline from calib-wizard's own --json
 * documents or accelcald's store file (with the history beside it); a
 * capture adds the poses, a thermal --json the thermal model.
 */
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include "api.h"
#include "base/file_read.h"
#include "capture/capture.h"
#include "clients/bus_client.h"
#include "commands/commands.h"
#include "store/calibration_history.h"
#include "views/calibration_view.h"
#include "views/output.h"
#include "views/report_document.h"
#include "views/report_model.h"

namespace accel::cli {

namespace {

// Regular files only, opened without blocking (a FIFO would hang the
// command), at most the size of the largest capture.
Outcome<std::string> readInput(const std::string& path) {
    auto text = readFileLimited(path, kMaxCaptureFileBytes);
    if (!text)
        return failure(ExitCode::BadInput, fmt::format("{}: {}", path, text.error().message));
    return *text;
}

Outcome<nlohmann::json> readJsonFile(const std::string& path) {
    auto text = readInput(path);
    if (!text)
        return std::unexpected(text.error());
    auto json = nlohmann::json::parse(*text, nullptr, false);
    if (json.is_discarded())
        return failure(ExitCode::BadInput, path + ": not JSON");
    return json;
}

// The JSON document at `path` added to `data` by `add`; the reason `add`
// gives for refusing it is the input's fault.
Outcome<void> addJsonFile(ReportData& data, const std::string& path,
                          std::optional<std::string> (*add)(ReportData&, const nlohmann::json&)) {
    auto doc = readJsonFile(path);
    if (!doc)
        return std::unexpected(doc.error());
    if (auto why = add(data, *doc))
        return failure(ExitCode::BadInput, path + ": " + *why);
    return {};
}

// --calibration: a JSON document of calib-wizard's, or accelcald's store file
// (its own parser, store/calibration_store.h) with the history kept beside
// it.  What is neither says why in one line.
Outcome<void> addCalibrationFile(ReportData& data, const std::string& path) {
    auto text = readInput(path);
    if (!text)
        return std::unexpected(text.error());
    const size_t first = text->find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (*text)[first] == '{') {
        auto json = nlohmann::json::parse(*text, nullptr, false);
        if (json.is_discarded())
            return failure(ExitCode::BadInput, path + ": not JSON");
        if (auto why = addCalibrationDocument(data, json))
            return failure(ExitCode::BadInput, path + ": " + *why);
        return {};
    }
    Result<CalibrationRecord> record = parseCalibration(*text);
    if (!record)
        return failure(ExitCode::BadInput,
                       fmt::format("{}: neither a calibration document (fit, check or show "
                                   "--json) nor a calibration store file: {}",
                                   path, record.error().message));
    addStoreRecord(data, *record);
    // accelcald keeps its history beside the store (history.<id>.conf).
    const std::string directory = std::filesystem::path(path).parent_path().string();
    HistoryListing history = listHistory(directory.empty() ? "." : directory);
    for (const std::string& problem : history.problems)
        std::fprintf(stderr, "calib-wizard: history file skipped: %s\n",
                     escapeControl(problem).c_str());
    addStoreHistory(data, history.entries);
    return {};
}

// A check's orientations replace those of a fit report.
std::optional<std::string> replaceCheckDocument(ReportData& data, const nlohmann::json& doc) {
    data.checked.clear();
    addCheckDocument(data, doc);
    return std::nullopt;
}

// Sensor.DriftHistory's points; none from an accelcald without the method
// (the report then draws the current value alone).
std::vector<std::pair<uint64_t, double>> readDriftTrail(const std::string& busAddress) {
    std::vector<std::pair<uint64_t, double>> points;
    auto bus = BusClient::connect(busAddress);
    if (!bus)
        return points;
    auto reply = (*bus)->call(api::kSensorInterface, "DriftHistory");
    if (!reply)
        return points;
    sd_bus_message* m = reply->get();
    if (sd_bus_message_enter_container(m, 'a', "(td)") < 0)
        return points;
    uint64_t atUs = 0;
    double mg = 0;
    while (sd_bus_message_read(m, "(td)", &atUs, &mg) > 0)
        points.emplace_back(atUs, mg);
    return points;
}

Outcome<void> fromDaemon(const Options& options, ReportData& data) {
    auto properties = readProperties(options.bus, {api::kSensorInterface});
    if (!properties)
        return std::unexpected(properties.error());
    const nlohmann::json& s = (*properties)[api::kSensorInterface];
    const CalibrationSummary calibration = calibrationFromSensor(s);
    if (!calibration.calibrated || !calibration.model)
        return failure(ExitCode::Failed, "No calibration in use: nothing to draw. Run "
                                         "'calib-wizard run', or give --calibration FILE.");
    if (auto why = addCalibrationDocument(data, calibrationToJson(calibration)))
        return failure(ExitCode::Failed, "accelcald's calibration: " + *why);
    const double rms = field<double>(s, "Drift", std::nan(""));
    addDrift(data, {{"rms_mg", std::isfinite(rms) ? nlohmann::json(rms) : nullptr},
                    {"bound_mg", field<double>(s, "DriftBound", 0)},
                    {"orientations", field<uint32_t>(s, "DriftOrientations", 0)}});
    addGyroProperties(data, s);
    addDriftTrail(data, readDriftTrail(options.bus),
                  uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count()));
    auto history = readHistory(options.bus);
    if (!history)
        return std::unexpected(history.error());
    const nlohmann::json entries = historyEntriesJson(*history);
    for (const nlohmann::json& entry : entries) {
        // The properties have no fit figures; the history's entry of the
        // calibration in use has them (leave-one-out).
        if (entry["current"] == true)
            (void)addCalibrationDocument(data, entry);
    }
    addHistory(data, entries);
    data.source = "accelcald (the calibration in use)";
    return {};
}

// Replaces `path` (not through a symbolic link) with `text`.
Outcome<void> writeOutput(const std::string& path, const std::string& text) {
    const std::string temporary = path + ".tmp";
    int fd = open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to create {}: {}", temporary, strerror(errno)));
    size_t done = 0;
    while (done < text.size()) {
        ssize_t n = write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            break;
        done += size_t(n);
    }
    const int error = errno;
    close(fd);
    if (done != text.size() || rename(temporary.c_str(), path.c_str()) < 0) {
        const int why = done != text.size() ? error : errno;
        unlink(temporary.c_str());
        return failure(ExitCode::Failed,
                       fmt::format("Failed to write {}: {}", path, strerror(why)));
    }
    return {};
}

} // namespace

Outcome<void> reportCommand(const Options& options) {
    const ReportOptions& o = options.report;
    const bool html = o.output.ends_with(".html") || o.output.ends_with(".htm");
    if (!html && !o.output.ends_with(".svg"))
        return failure(ExitCode::Usage, "--output: name a .svg or an .html file");

    ReportData data;
    if (o.calibration) {
        if (auto added = addCalibrationFile(data, *o.calibration); !added)
            return added;
        data.source = std::filesystem::path(*o.calibration).filename().string();
    } else if (auto daemon = fromDaemon(options, data); !daemon) {
        return daemon;
    }
    if (o.capture) {
        auto text = readInput(*o.capture);
        if (!text)
            return std::unexpected(text.error());
        auto capture = parseCaptureJson(*text);
        if (!capture)
            return failure(ExitCode::BadInput,
                           fmt::format("{}: {}", *o.capture, capture.error().message));
        data.poses.clear(); // the capture's, rather than a fit report's own
        addCapture(data, *capture);
    }
    if (o.check)
        if (auto added = addJsonFile(data, *o.check, replaceCheckDocument); !added)
            return added;
    if (o.thermal)
        if (auto added = addJsonFile(data, *o.thermal, addThermalDocument); !added)
            return added;
    if (auto written = writeOutput(o.output, html ? reportHtml(data) : reportSvg(data)); !written)
        return written;
    printLine(fmt::format("Report written to {}: {} poses, {} orientations checked{}{}",
                          escapeControl(o.output), data.poses.size(), data.checked.size(),
                          data.thermal ? ", thermal model" : "", data.gyro ? ", gyro bias" : ""));
    return {};
}

} // namespace accel::cli
