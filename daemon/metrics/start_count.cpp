// SPDX-License-Identifier: LGPL-2.1-or-later
#include "metrics/start_count.h"

#include <cerrno>
#include <cstdlib>
#include <limits>

#include <fmt/core.h>

#include "metrics/metrics_file.h"

namespace accel {

namespace {

// "18446744073709551615\n" and a little room: a larger file is not ours.
constexpr size_t kMaxStartCountBytes = 64;

} // namespace

std::string runtimeDirectory() {
    const char* value = std::getenv("RUNTIME_DIRECTORY");
    if (!value || value[0] != '/')
        return {};
    std::string_view first(value);
    first = first.substr(0, first.find(':')); // several RuntimeDirectory= entries
    return std::string(first.substr(0, 4096));
}

bool parseStartCount(std::string_view text, uint64_t& count) {
    if (text.ends_with('\n'))
        text.remove_suffix(1);
    if (text.empty() || text.size() > 20)
        return false;
    uint64_t value = 0;
    for (char c : text) {
        if (c < '0' || c > '9')
            return false;
        const uint64_t digit = uint64_t(c - '0');
        if (value > (std::numeric_limits<uint64_t>::max() - digit) / 10)
            return false;
        value = value * 10 + digit;
    }
    count = value;
    return true;
}

Result<StartCount> countStart(const std::string& directory) {
    StartCount result;
    uint64_t before = 0;
    Result<std::string> text = readFileIn(directory, kStartCountFileName, kMaxStartCountBytes);
    if (text) {
        if (!parseStartCount(*text, before))
            result.problem = fmt::format("{}/{} holds no count: counting from this start",
                                         directory, kStartCountFileName);
    } else if (text.error().code != -ENOENT) {
        // A directory that is refused fails the write below as well.
        result.problem = fmt::format("{}: counting from this start", text.error().message);
    }
    result.starts = before == std::numeric_limits<uint64_t>::max() ? before : before + 1;
    if (Result<void> written =
            replaceFileIn(directory, kStartCountFileName, fmt::format("{}\n", result.starts));
        !written)
        return std::unexpected(written.error());
    return result;
}

} // namespace accel
