// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "base/result.h"
#include "store/daemon_config.h"

namespace accel {

/*
 * accelcald's command line: --config F plus one flag per setting of
 * accelcald.conf (--uri, --device, --rate, --socket, --calibration, --bus,
 * --log-level, --gravity, ...).  The flags are kept as text and applied
 * over the file with the same applyDaemonSetting() the file uses, so a value
 * means the same in either place; they also win again on every SIGHUP
 * reload.
 */
struct CommandLine {
    std::string configPath;
    bool configGiven = false;                                  // an explicit --config must exist
    std::vector<std::pair<std::string, std::string>> settings; // flag name, value
};

// Parses argv.  Returns nullopt-like exit: `exitCode` set when the program
// should exit now (--help, --version, a usage error), with the message
// already printed.
struct ParsedCommandLine {
    CommandLine commandLine;
    std::optional<int> exitCode;
};
ParsedCommandLine parseCommandLine(int argc, char** argv);

/*
 * The effective configuration: the file (missing is fine unless it was
 * named with --config) with the flags laid over it.
 */
Result<DaemonConfig> loadEffectiveConfig(const CommandLine& commandLine);

} // namespace accel
