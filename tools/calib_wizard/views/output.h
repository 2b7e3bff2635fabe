// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

namespace accel::cli {

// A member of a JSON object if it has the expected type, else the fallback:
// replies from a newer or older daemon may lack keys.
template <typename T>
T field(const nlohmann::json& object, const char* key, T fallback) {
    auto it = object.find(key);
    if (it == object.end())
        return fallback;
    if constexpr (std::is_same_v<T, std::string>) {
        return it->is_string() ? it->get<std::string>() : fallback;
    } else if constexpr (std::is_same_v<T, bool>) {
        return it->is_boolean() ? it->get<bool>() : fallback;
    } else {
        return it->is_number() ? it->get<T>() : fallback;
    }
}

void printLines(const std::vector<std::string>& lines);
void printLine(const std::string& line);
// Text of our own making, as it is (tabs and all): whatever in it came from
// outside was escaped where it was put in.
void printText(const std::string& text);
// One JSON document on stdout, newline-terminated: pretty-printed, or on
// one line after setJsonShort(true) (--json=short).
void printJson(const nlohmann::json& value);
void setJsonShort(bool enabled);

// "2026-12-12 10:15:00 UTC" from microseconds since the epoch ("never" for 0).
std::string formatTimestampUs(uint64_t microseconds);
// ISO 8601 for scripts, "2026-12-12T10:15:00.123456Z" ("" for 0).
std::string formatIsoTimestampUs(uint64_t microseconds);

} // namespace accel::cli
