// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>

#include <sys/types.h>

#include "base/result.h"

namespace accel {

/*
 * Replaces `path` with `contents` so that, whatever happens (a crash, power
 * loss, SIGKILL, a full disk), the path holds either the old file or the new
 * one, complete:
 *
 *   1. an unnamed file (O_TMPFILE) in the same directory, or a named
 *      temporary one where the file system lacks O_TMPFILE,
 *   2. all of `contents` written and fsync'ed,
 *   3. linked under a temporary name and renamed over `path`,
 *   4. the directory fsync'ed, so that the rename itself is durable.
 *
 * On failure nothing but the temporary file is touched, and that is removed.
 */
Result<void> writeFileAtomic(const std::string& path, std::string_view contents, mode_t mode);

} // namespace accel
