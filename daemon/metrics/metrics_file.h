// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "base/result.h"

namespace accel {

// The file node exporter's textfile collector reads (it reads *.prom only).
inline constexpr std::string_view kMetricsFileName = "accelcal.prom";

/*
 * Replaces `directory`/accelcal.prom with `text`, atomically: a temporary
 * file in the same directory (its name does not end in .prom, so the
 * collector never reads it half written), mode 0644 for the collector's
 * user, then rename().  No fsync: after a crash the collector finds the old
 * file or the new one, whole, and the next write is seconds away.
 *
 * The directory is someone else's interface, so it is checked first, and
 * the error says what is wrong: a symbolic link (refused: whoever can change
 * it chooses where accelcald writes), not a directory, owned by a user other
 * than accelcald's or root, writable by every user without the sticky bit,
 * or not writable.
 */
Result<void> writeMetricsFile(const std::string& directory, std::string_view text);

// The same for any file `name` of `directory` (the start count,
// start_count.h): the same checks, the same atomic replacement, mode 0644.
Result<void> replaceFileIn(const std::string& directory, std::string_view name,
                           std::string_view text);

// The text of `directory`/`name`, after the same checks of the directory: a
// regular file of at most `maxSize` bytes, no link followed (base/file_read.h).
// A missing file gives code -ENOENT.
Result<std::string> readFileIn(const std::string& directory, std::string_view name, size_t maxSize);

// Removes `directory`/accelcal.prom (absent is fine), after the same checks.
Result<void> removeMetricsFile(const std::string& directory);

} // namespace accel
