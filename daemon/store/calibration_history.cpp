// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/calibration_history.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include <dirent.h>
#include <fmt/core.h>
#include <unistd.h>

#include "base/log.h"

namespace accel {

namespace {

constexpr std::string_view kHistoryPrefix = "history.";
constexpr std::string_view kHistorySuffix = ".conf";

// Names looked at per listing: the limit's worth and room for strays, but
// never an unbounded scan of whatever the directory holds.
constexpr size_t kMaxHistoryFiles = 2 * kMaxHistoryLimit + 28;

// Ids the daemon makes are 32 hex digits; anything else that a file name
// may hold as it is.
bool fileNameSafe(std::string_view id) {
    if (id.empty() || id.size() > 64)
        return false;
    return std::all_of(id.begin(), id.end(), [](unsigned char c) {
        return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
               c == '-' || c == '_';
    });
}

uint64_t fnv1a(std::string_view text) {
    uint64_t hash = 0xcbf29ce484222325ULL;
    for (unsigned char c : text) {
        hash ^= c;
        hash *= 0x100000001b3ULL;
    }
    return hash;
}

bool historyName(std::string_view name) {
    return name.size() > kHistoryPrefix.size() + kHistorySuffix.size() &&
           name.starts_with(kHistoryPrefix) && name.ends_with(kHistorySuffix);
}

std::string joinPath(const std::string& directory, std::string_view name) {
    return directory.ends_with('/') ? directory + std::string(name)
                                    : directory + "/" + std::string(name);
}

} // namespace

std::string historyFileName(const CalibrationRecord& record) {
    if (fileNameSafe(record.id))
        return fmt::format("{}{}{}", kHistoryPrefix, record.id, kHistorySuffix);
    return fmt::format("{}x{:016x}{}", kHistoryPrefix, fnv1a(record.id), kHistorySuffix);
}

HistoryListing listHistory(const std::string& directory) {
    HistoryListing listing;
    DIR* dir = ::opendir(directory.c_str());
    if (!dir) {
        if (errno != ENOENT)
            listing.problems.push_back(fmt::format("Failed to read the history in {}: {}",
                                                   directory, std::strerror(errno)));
        return listing;
    }
    std::vector<std::string> names;
    while (const struct dirent* entry = ::readdir(dir)) {
        if (!historyName(entry->d_name))
            continue;
        if (names.size() == kMaxHistoryFiles) {
            listing.problems.push_back(
                fmt::format("{}: more than {} history files; the rest are not read", directory,
                            kMaxHistoryFiles));
            break;
        }
        names.emplace_back(entry->d_name);
    }
    ::closedir(dir);
    std::sort(names.begin(), names.end());

    for (const std::string& name : names) {
        // loadCalibration() reads like the store: O_NONBLOCK | O_NOFOLLOW,
        // a regular file of bounded size, then parses and validates.
        Result<CalibrationRecord> record = loadCalibration(joinPath(directory, name));
        if (!record) {
            listing.problems.push_back(record.error().message);
            continue;
        }
        listing.entries.push_back({std::move(*record), name});
    }
    std::stable_sort(listing.entries.begin(), listing.entries.end(),
                     [](const HistoryEntry& a, const HistoryEntry& b) {
                         return a.record.createdAtUs > b.record.createdAtUs;
                     });
    return listing;
}

Result<CalibrationRecord> findHistory(const HistoryListing& listing, std::string_view id) {
    for (const HistoryEntry& entry : listing.entries)
        if (entry.record.id == id)
            return entry.record;
    const HistoryEntry* match = nullptr;
    if (id.size() >= 4) {
        for (const HistoryEntry& entry : listing.entries) {
            if (!entry.record.id.starts_with(id))
                continue;
            if (match && match->record.id != entry.record.id)
                return fail(ErrorKind::InvalidArgs,
                            fmt::format("'{}' is the start of more than one calibration id in "
                                        "the history: give more of it",
                                        id));
            match = &entry;
        }
    }
    if (!match)
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("No calibration '{}' in the history (calib-wizard history lists "
                                "them)",
                                id));
    return match->record;
}

Result<void> addToHistory(const std::string& directory, const CalibrationRecord& record,
                          unsigned limit, std::string_view keepId) {
    const std::string name = historyFileName(record);
    const std::string path = joinPath(directory, name);
    Result<CalibrationRecord> existing = loadCalibration(path);
    if (!existing || existing->id != record.id) {
        if (Result<void> saved = saveCalibration(path, record); !saved)
            return fail(saved.error(), "Failed to keep the calibration in the history");
    }

    HistoryListing listing = listHistory(directory);
    unsigned kept = 0;
    for (const HistoryEntry& entry : listing.entries)
        if (entry.record.id == keepId)
            kept = 1;
    for (const HistoryEntry& entry : listing.entries) {
        if (entry.record.id == keepId)
            continue;
        if (kept < limit) {
            ++kept;
            continue;
        }
        // Only entries that read as calibrations are ours to remove.
        if (::unlink(joinPath(directory, entry.file).c_str()) == 0)
            log::info("Removed {} from the history (history keeps {})", entry.file, limit);
        else if (errno != ENOENT)
            log::warning("Failed to remove {} from the history: {}", entry.file,
                         std::strerror(errno));
    }
    return {};
}

} // namespace accel
