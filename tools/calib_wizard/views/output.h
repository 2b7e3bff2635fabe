// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clients/json_field.h" // field(): what prints JSON reads it

namespace accel::cli {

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
