// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string_view>

#include <fmt/core.h>

/*
 * Logging to stderr, one line per message.  Each line starts with a syslog
 * "<N>" priority prefix, which journald parses when we run under systemd;
 * the prefix is left out when stderr is a terminal.  Levels are syslog's own
 * numbers (LOG_ERR = 3 ... LOG_DEBUG = 7), never private ones.
 */
namespace accel::log {

enum class Level : int {
    Emergency = 0,
    Alert = 1,
    Critical = 2,
    Error = 3,
    Warning = 4,
    Notice = 5,
    Info = 6,
    Debug = 7,
};

void setMaxLevel(Level level);
Level maxLevel();
bool enabled(Level level);

// "err", "warning", "info", "debug", ... or a number 0-7.
std::optional<Level> parseLevel(std::string_view text);

void write(Level level, std::string_view message);

template <typename... Args>
void message(Level level, fmt::format_string<Args...> format, Args&&... args) {
    if (enabled(level))
        write(level, fmt::format(format, std::forward<Args>(args)...));
}

template <typename... Args>
void error(fmt::format_string<Args...> format, Args&&... args) {
    message(Level::Error, format, std::forward<Args>(args)...);
}
template <typename... Args>
void warning(fmt::format_string<Args...> format, Args&&... args) {
    message(Level::Warning, format, std::forward<Args>(args)...);
}
template <typename... Args>
void notice(fmt::format_string<Args...> format, Args&&... args) {
    message(Level::Notice, format, std::forward<Args>(args)...);
}
template <typename... Args>
void info(fmt::format_string<Args...> format, Args&&... args) {
    message(Level::Info, format, std::forward<Args>(args)...);
}
template <typename... Args>
void debug(fmt::format_string<Args...> format, Args&&... args) {
    message(Level::Debug, format, std::forward<Args>(args)...);
}

} // namespace accel::log
