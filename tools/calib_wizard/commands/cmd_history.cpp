// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cstdio>

#include <fmt/format.h>

#include "api.h"
#include "clients/bus_client.h"
#include "commands/commands.h"
#include "views/calibration_view.h"
#include "views/output.h"
#include "views/prompt.h"

/*
 * history, restore and reset: the calibrations kept by accelcald
 * (Sensor.ListHistory, Restore, Reset; docs/dbus-api.md#history).
 */
namespace accel::cli {

namespace {

// Ids are 32 hex digits; this many are shown and enough to restore by.
constexpr size_t kShortId = 12;

std::string shortId(const std::string& id) {
    return id.substr(0, kShortId);
}

std::string milliG(const nlohmann::json& metrics, const char* key) {
    auto it = metrics.find(key);
    if (it == metrics.end() || !it->is_number())
        return "-";
    return formatMilliG(it->get<double>());
}

} // namespace

Outcome<History> readHistory(const std::string& busAddress) {
    auto bus = BusClient::connect(busAddress);
    if (!bus)
        return std::unexpected(bus.error());
    auto reply = (*bus)->call(api::kSensorInterface, "ListHistory");
    if (!reply)
        return std::unexpected(reply.error());
    sd_bus_message* m = reply->get();
    History history;
    if (sd_bus_message_enter_container(m, 'a', "a{sv}") < 0)
        return failure(ExitCode::Failed, "Failed to parse the history: expected aa{sv}");
    while (sd_bus_message_at_end(m, false) == 0) {
        auto entry = readVardict(m);
        if (!entry)
            return std::unexpected(entry.error());
        history.entries.push_back(std::move(*entry));
    }
    const char* text = nullptr;
    int r = 0;
    if (sd_bus_message_exit_container(m) < 0 || sd_bus_message_enter_container(m, 'a', "s") < 0)
        return failure(ExitCode::Failed, "Failed to parse the history's skipped files");
    while ((r = sd_bus_message_read(m, "s", &text)) > 0)
        history.skipped.emplace_back(text ? text : "");
    if (r < 0 || sd_bus_message_exit_container(m) < 0)
        return failure(ExitCode::Failed, "Failed to parse the history's skipped files");
    return history;
}

nlohmann::json historyEntriesJson(const History& history) {
    nlohmann::json entries = nlohmann::json::array();
    for (const nlohmann::json& entry : history.entries) {
        nlohmann::json out = calibrationToJson(calibrationFromHistoryEntry(entry));
        out["current"] = field<bool>(entry, "current", false);
        entries.push_back(std::move(out));
    }
    return entries;
}

Outcome<void> historyCommand(const Options& options) {
    auto history = readHistory(options.bus);
    if (!history)
        return std::unexpected(history.error());

    // Skipped files are a problem to mention, not a failure of the listing.
    for (const std::string& skipped : history->skipped)
        std::fprintf(stderr, "calib-wizard: skipped a history file: %s\n",
                     escapeControl(skipped).c_str());

    if (options.json) {
        printJson({{"history", historyEntriesJson(*history)}, {"skipped", history->skipped}});
        return {};
    }

    std::vector<std::string> lines;
    if (history->entries.empty()) {
        lines.push_back("No calibration in the history yet: accelcald keeps each one saved or "
                        "reset ('history' in accelcald.conf, 10 by default).");
        printLines(lines);
        return {};
    }
    lines.push_back(fmt::format("{} calibration{} kept, newest first (* in use):",
                                history->entries.size(), history->entries.size() == 1 ? "" : "s"));
    lines.push_back(fmt::format("    {:<12}  {:<23}  {:<15}  {:>9}  {:>9}", "ID", "MADE", "METHOD",
                                "RESIDUAL", "ACCURACY"));
    for (const nlohmann::json& entry : history->entries) {
        const CalibrationSummary c = calibrationFromHistoryEntry(entry);
        lines.push_back(fmt::format("  {} {:<12}  {:<23}  {:<15}  {:>9}  {:>9}",
                                    field<bool>(entry, "current", false) ? '*' : ' ', shortId(c.id),
                                    formatTimestampUs(c.createdAtUs), c.method,
                                    milliG(c.metrics, "residual_rms"),
                                    milliG(c.metrics, "loo_rms")));
    }
    lines.push_back("RESIDUAL: rms of |a| - g at the poses; ACCURACY: leave-one-out rms (12 or 18 "
                    "poses), '-' when not estimated.");
    lines.push_back("Make one the calibration in use: calib-wizard restore ID");
    printLines(lines);
    return {};
}

Outcome<void> restoreCommand(const Options& options) {
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    auto reply = (*bus)->call(api::kSensorInterface, "Restore", [&](sd_bus_message* m) {
        return sd_bus_message_append(m, "s", options.restoreId.c_str());
    });
    if (!reply)
        return std::unexpected(reply.error());
    auto id = (*bus)->stringProperty(api::kSensorInterface, "CalibrationId");
    printLine(fmt::format("Calibration {} restored: it is in use now; the one it replaced stays "
                          "in the history.",
                          id ? *id : options.restoreId));
    return {};
}

Outcome<void> resetCommand(const Options& options) {
    auto connected = connectAndRead(options.bus, {api::kSensorInterface});
    if (!connected)
        return std::unexpected(connected.error());
    const CalibrationSummary c =
        calibrationFromSensor(connected->properties.at(api::kSensorInterface));
    // Only a calibration in use is worth a question: without one, Reset
    // only removes a store accelcald ignores (it says why in status).
    if (c.calibrated) {
        const std::string question =
            fmt::format("Reset calibration {} made {}? Readings become uncalibrated; it stays in "
                        "the history ('calib-wizard restore {}' undoes this). [y/N] ",
                        shortId(c.id), formatTimestampUs(c.createdAtUs), shortId(c.id));
        if (!askYesNo(escapeControl(question),
                      options.yes ? std::optional<bool>(true) : std::nullopt))
            return failure(ExitCode::Cancelled, "Nothing reset.");
    }
    auto reply = connected->client->call(api::kSensorInterface, "Reset");
    if (!reply)
        return std::unexpected(reply.error());
    if (c.calibrated)
        printLine(fmt::format("Calibration {} removed: readings are now uncalibrated (counts x "
                              "scale). 'calib-wizard restore {}' brings it back.",
                              shortId(c.id), shortId(c.id)));
    else
        printLine("No calibration was in use: readings stay uncalibrated (counts x scale).");
    return {};
}

} // namespace accel::cli
