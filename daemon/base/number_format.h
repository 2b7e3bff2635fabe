// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>

/*
 * Locale-independent number text.  Files in /etc and lines on the socket must
 * read the same under a comma-decimal locale, and a double written and read
 * back must be bit-identical.  std::to_chars/from_chars give both; printf and
 * strtod give neither.
 */
namespace accel {

// Shortest text that reads back as exactly `value` ("0.000598", "-1e-07").
// Non-finite values are written as "nan", "inf", "-inf".
std::string formatDouble(double value);

// Appends formatDouble(value) to `out` without a temporary string.
void appendDouble(std::string& out, double value);

// The whole of `text` must be a number (surrounding blanks allowed); no
// locale, no hex, no trailing garbage.  Non-finite results are refused unless
// `allowNonFinite`.
std::optional<double> parseDouble(std::string_view text, bool allowNonFinite = false);

std::optional<long long> parseInteger(std::string_view text);

} // namespace accel
