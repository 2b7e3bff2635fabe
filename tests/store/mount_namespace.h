// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>
#include <string>

/*
 * Runs a check in a forked child that has a private mount namespace, so a
 * test can mount a tiny or read-only tmpfs without touching the host.  Root
 * gets a plain mount namespace; anyone else a user namespace too (Debian
 * allows unprivileged ones), which is where package builds run.
 */
namespace accel::test {

struct ChildResult {
    bool started = false; // false: no namespace could be made (see message)
    std::string message;  // the check's failure, empty when it passed
};

// `check` returns "" on success or what went wrong.
ChildResult runInMountNamespace(const std::function<std::string()>& check);

// Mounts a tmpfs of `sizeBytes` on `dir`; "" or the error.
std::string mountTmpfs(const std::string& dir, size_t sizeBytes);
// Remounts the tmpfs on `dir` read-only; "" or the error.
std::string remountReadOnly(const std::string& dir);

} // namespace accel::test
