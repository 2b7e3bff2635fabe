// SPDX-License-Identifier: LGPL-2.1-or-later
#include "base/log.h"

#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <string>

#include <unistd.h>

#include "base/text_escape.h"

namespace accel::log {

namespace {

std::atomic<int> gMaxLevel{static_cast<int>(Level::Info)};

bool stderrIsTerminal() {
    static const bool tty = isatty(STDERR_FILENO) == 1;
    return tty;
}

} // namespace

void setMaxLevel(Level level) {
    gMaxLevel.store(static_cast<int>(level), std::memory_order_relaxed);
}

Level maxLevel() {
    return static_cast<Level>(gMaxLevel.load(std::memory_order_relaxed));
}

bool enabled(Level level) {
    return static_cast<int>(level) <= gMaxLevel.load(std::memory_order_relaxed);
}

std::optional<Level> parseLevel(std::string_view text) {
    static constexpr std::array<std::string_view, 8> names = {"emerg",   "alert",  "crit", "err",
                                                              "warning", "notice", "info", "debug"};
    for (size_t i = 0; i < names.size(); ++i)
        if (text == names[i])
            return static_cast<Level>(i);
    if (text == "error")
        return Level::Error;
    if (text == "warn")
        return Level::Warning;

    int value = -1;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc() && end == text.data() + text.size() && value >= 0 && value <= 7)
        return static_cast<Level>(value);
    return std::nullopt;
}

void write(Level level, std::string_view message) {
    // Build the whole line first and emit it with one write(2), so that
    // lines from different threads or processes never interleave.
    std::string line;
    line.reserve(message.size() + 5);
    if (!stderrIsTerminal()) {
        line += '<';
        line += static_cast<char>('0' + static_cast<int>(level));
        line += '>';
    }
    // One message, one line: text from files, devices and peers cannot
    // forge a second line or drive the terminal (base/text_escape.h).
    line += hasControl(message) ? escapeControl(message) : std::string(message);
    line += '\n';

    const char* data = line.data();
    size_t left = line.size();
    while (left > 0) {
        ssize_t n = ::write(STDERR_FILENO, data, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return; // Nowhere left to report a failure to log.
        }
        data += n;
        left -= static_cast<size_t>(n);
    }
}

} // namespace accel::log
