// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/fd_budget.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <dirent.h>
#include <sys/resource.h>

#include "base/log.h"

namespace accel::stream {

size_t openFdCount() {
    DIR* dir = opendir("/proc/self/fd");
    if (!dir)
        return 0;
    size_t count = 0;
    while (const dirent* entry = readdir(dir))
        if (entry->d_name[0] != '.')
            ++count;
    closedir(dir);
    return count > 0 ? count - 1 : 0; // not the directory's own fd
}

uint64_t fdSoftLimit() {
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) < 0)
        return 1024;
    return limit.rlim_cur == RLIM_INFINITY ? UINT64_MAX : uint64_t(limit.rlim_cur);
}

uint64_t raiseFdSoftLimit(uint64_t wanted) {
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) < 0)
        return 1024;
    if (limit.rlim_cur == RLIM_INFINITY || limit.rlim_cur >= wanted)
        return fdSoftLimit();
    // Only as far as needed, not to the hard limit: a library that still
    // uses select() breaks on descriptors above 1024, and this keeps them
    // out of reach unless max-clients asks for them.
    const rlim_t target =
        limit.rlim_max == RLIM_INFINITY ? rlim_t(wanted) : std::min(rlim_t(wanted), limit.rlim_max);
    if (target > limit.rlim_cur) {
        const rlim_t before = limit.rlim_cur;
        limit.rlim_cur = target;
        if (setrlimit(RLIMIT_NOFILE, &limit) < 0)
            log::warning("Failed to raise the descriptor limit from {} to {}: {}", before, target,
                         std::strerror(errno));
        else
            log::info("Raised the descriptor limit from {} to {} for the readings clients", before,
                      target);
    }
    return fdSoftLimit();
}

} // namespace accel::stream
