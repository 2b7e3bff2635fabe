// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

#include <sys/types.h>

#include "base/result.h"
#include "base/unique_fd.h"

namespace accel::stream {

/*
 * Creates a listening, non-blocking AF_UNIX stream socket at `path`: the
 * parent directory is created if missing, a stale socket (nobody accepting)
 * is replaced, a live one or any other file is an error.  The socket gets
 * `mode` and, when the group exists, `group`.  Permissions are set before
 * listen(), so nobody can connect while they are still wrong.
 */
Result<UniqueFd> createListenSocket(const std::string& path, mode_t mode, const std::string& group);

// Checks an inherited fd (socket activation): an AF_UNIX stream socket in
// listening state; makes it non-blocking and close-on-exec.
Result<UniqueFd> adoptListenSocket(int fd);

// The filesystem path a listening socket is bound to ("" if abstract/none).
std::string boundPath(int fd);

} // namespace accel::stream
