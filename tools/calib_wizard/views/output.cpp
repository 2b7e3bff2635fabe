// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/output.h"

#include <cstdio>
#include <ctime>

#include <fmt/chrono.h>
#include <fmt/format.h>

#include "base/text_escape.h"

namespace accel::cli {

namespace {

void writeLine(const std::string& line) {
    std::fwrite(line.data(), 1, line.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);
}

} // namespace

void printLine(const std::string& untrusted) {
    // Labels, reasons and file text come from files people exchange and
    // from the daemon: never let them drive the terminal.
    writeLine(escapeControl(untrusted));
}

void printText(const std::string& text) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
}

void printLines(const std::vector<std::string>& lines) {
    for (const std::string& line : lines)
        printLine(line);
}

namespace {
bool jsonShort = false;
} // namespace

void setJsonShort(bool enabled) {
    jsonShort = enabled;
}

void printJson(const nlohmann::json& value) {
    // Replace invalid UTF-8 rather than throw: a device name is not ours.
    // JSON escapes control characters in strings itself; its own line
    // breaks are the pretty-printing.
    writeLine(value.dump(jsonShort ? -1 : 2, ' ', false, nlohmann::json::error_handler_t::replace));
}

namespace {

// The UTC calendar time of a time in microseconds since the epoch (its
// whole seconds).
std::tm utcTime(uint64_t microseconds) {
    const std::time_t seconds = static_cast<std::time_t>(microseconds / 1000000);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    return utc;
}

} // namespace

std::string formatTimestampUs(uint64_t microseconds) {
    if (microseconds == 0)
        return "never";
    return fmt::format("{:%Y-%m-%d %H:%M:%S} UTC", utcTime(microseconds));
}

std::string formatIsoTimestampUs(uint64_t microseconds) {
    if (microseconds == 0)
        return "";
    return fmt::format("{:%Y-%m-%dT%H:%M:%S}.{:06}Z", utcTime(microseconds),
                       microseconds % 1000000);
}

} // namespace accel::cli
