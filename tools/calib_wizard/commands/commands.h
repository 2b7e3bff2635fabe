// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clients/exit_code.h"
#include "commands/options.h"

namespace accel::cli {

// One function per subcommand; each prints its own output.  A Failure is
// printed by main() and decides the exit code.
Outcome<void> runCommand(const Options& options);
Outcome<void> statusCommand(const Options& options);
Outcome<void> showCommand(const Options& options);
Outcome<void> resetCommand(const Options& options);
Outcome<void> historyCommand(const Options& options);
Outcome<void> restoreCommand(const Options& options);
Outcome<void> watchCommand(const Options& options);
Outcome<void> fitCommand(const Options& options);
Outcome<void> exportCommand(const Options& options);
Outcome<void> checkCommand(const Options& options);
Outcome<void> thermalCommand(const Options& options);
Outcome<void> reportCommand(const Options& options);
Outcome<void> noiseCommand(const Options& options);

// An offline command's failure (fit, noise, thermal --fit): with --json
// also {"status": "error", "reason"} on stdout.
std::unexpected<Failure> offlineFailure(const Options& options, ExitCode code,
                                        const std::string& reason);

class BusClient;
// Sensor.ListHistory: the entries as JSON vardicts, and the files skipped.
struct History {
    std::vector<nlohmann::json> entries;
    std::vector<std::string> skipped;
};
// Connects to accelcald on `busAddress` and reads its history.
Outcome<History> readHistory(const std::string& busAddress);
// The entries as calibration documents (calibrationToJson()), each with
// "current": what `history --json` prints and the report draws.
nlohmann::json historyEntriesJson(const History& history);
// Creates `path` (a new file) and has the daemon write the session's capture into it.
Outcome<void> exportCaptureTo(BusClient& bus, const std::string& path);

} // namespace accel::cli
