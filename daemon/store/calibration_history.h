// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "store/calibration_store.h"

/*
 * The calibration history: the last N calibrations that were in use, each
 * a calibration file of its own (the format of calibration_store.h) beside
 * the store, named history.<id>.conf, so that a Reset or a new Save can be
 * undone (Restore).  Every file is read like the store (no link followed,
 * no FIFO opened, bounded size) and written like it (atomically); a file
 * that does not read is reported and skipped, never fatal, and never
 * removed: it is not necessarily ours.
 */
namespace accel {

inline constexpr unsigned kDefaultHistoryLimit = 10;
inline constexpr unsigned kMaxHistoryLimit = 100;

struct HistoryEntry {
    CalibrationRecord record;
    std::string file; // the name in the directory, e.g. history.3f2a....conf
};

struct HistoryListing {
    std::vector<HistoryEntry> entries; // newest first (by creation time)
    std::vector<std::string> problems; // one sentence per file skipped
};

// The name of `record`'s history file: history.<id>.conf, or, for an id
// that cannot be a file name, history.x<hash>.conf.
std::string historyFileName(const CalibrationRecord& record);

// Every history file in `directory`; reading stops after kMaxHistoryFiles
// names, so that a directory full of junk cannot stall the caller.
HistoryListing listHistory(const std::string& directory);

// The entry whose id is `id`, or the only one whose id starts with it (at
// least 4 characters).  InvalidArgs when there is none or more than one.
Result<CalibrationRecord> findHistory(const HistoryListing& listing, std::string_view id);

/*
 * Keeps `record` in the history of `directory` (written atomically, unless
 * its file is there already), then removes the oldest readable entries
 * beyond `limit`, never the one whose id is `keepId` (the calibration in
 * use).  Blocking file work: run it off the event loop.
 */
Result<void> addToHistory(const std::string& directory, const CalibrationRecord& record,
                          unsigned limit, std::string_view keepId);

} // namespace accel
