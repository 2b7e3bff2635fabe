// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "base/result.h"

/*
 * accelcald's restarts since the system booted, for the metrics
 * (accelcal_restarts_total): systemd tells a service nothing of its earlier
 * runs, so each start counts itself in a file of the service's runtime
 * directory, /run/accelcal/starts.  /run is a tmpfs: the file outlives a
 * restart of the service (accelcald.service keeps the directory,
 * RuntimeDirectoryPreserve=yes) and is gone after a reboot, so the count is
 * "since boot", a counter that resets at boot as Prometheus counters may.
 * Only a start with metrics-dir set counts itself (with metrics off
 * accelcald writes nothing there).
 */
namespace accel {

inline constexpr std::string_view kStartCountFileName = "starts";

// The directory systemd gives the service for RuntimeDirectory=
// ($RUNTIME_DIRECTORY, its first entry); empty when unset or not absolute
// (accelcald run by hand): then nothing is counted.
std::string runtimeDirectory();

// Counts this start in `directory`/starts (checked and replaced as the
// metrics file is, metrics_file.h) and returns the starts counted, this one
// included: 1 for the first since boot.  A file that holds no count (not a
// decimal number on one line) is counted from again, and says so.
struct StartCount {
    uint64_t starts = 0;
    std::string problem; // why an existing file was not taken; empty if it was
};
Result<StartCount> countStart(const std::string& directory);

// The count in a file's text ("7\n"): false, `count` untouched, when the
// text is not a decimal number of 64 bits, alone on its line.
bool parseStartCount(std::string_view text, uint64_t& count);

} // namespace accel
