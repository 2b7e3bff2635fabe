// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string>

#include "base/result.h"
#include "base/unique_fd.h"

namespace accel {

/*
 * How every file from outside is read, by the daemon (its configuration, the
 * calibration store and its history) and by calib-wizard (a thermal
 * recording): whoever can put something in place of the file must not be
 * able to stop the reader or make it read without end.  A FIFO opened
 * without O_NONBLOCK waits for a writer (in the daemon: at start, no
 * READY=1; on SIGHUP, the event loop and with it the watchdog stop), a read
 * from a device never ends, a symbolic link leads anywhere.
 */

// Whether the last component of a path may be a symbolic link: never for the
// files the daemon owns (whoever can write beside them could point them
// anywhere), while a file a person names on calib-wizard's command line is
// theirs to reach through a link.
enum class Links { Refuse, Follow };

// Opens `path` with `flags` (O_RDONLY, O_RDWR, ...) as a regular file only.
// The open never blocks, never makes a terminal ours and, unless `links`
// says so, never follows a symbolic link; a link, FIFO, device, socket or
// directory in place of the file is refused with a message naming what it
// is.  The descriptor is close-on-exec and back in blocking mode.
Result<UniqueFd> openRegularFile(const std::string& path, int flags, Links links = Links::Refuse);

// The rest of the file open at `fd` (from its offset) if the file holds at
// most `maxSize` bytes: a larger one is refused (-EFBIG), not read half,
// also when it grows while it is read.  `path` is what messages call it.
Result<std::string> readLimited(int fd, const std::string& path, size_t maxSize);

// The whole of the regular file at `path`, of at most `maxSize` bytes: the
// two above, for a file that is only read.
Result<std::string> readFileLimited(const std::string& path, size_t maxSize,
                                    Links links = Links::Refuse);

} // namespace accel
