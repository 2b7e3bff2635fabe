// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"

/*
 * INI text as a flat list of entries, read with inih.  Both files in
 * /etc/accelcal are INI; callers want every key with its line number (to say
 * where a bad value is) and in file order (to find unknown and repeated
 * keys), which INIReader's map does not keep.
 */
namespace accel {

struct IniEntry {
    std::string section; // "" for keys before the first [section]
    std::string key;
    std::string value;
    unsigned line = 0; // 1-based
};

// Fails on the first syntax error, naming its line: "line 4: expected
// 'key = value' or '[section]'".  NUL bytes and over-long lines are refused.
Result<std::vector<IniEntry>> parseIni(std::string_view text);

// The blank-separated (space, tab) words of a value: "1 -2  3" -> 1, -2, 3.
std::vector<std::string_view> splitWords(std::string_view value);

} // namespace accel
