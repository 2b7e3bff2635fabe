// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

namespace accel {

// The text without blanks (spaces, tabs, CR) at either end.
std::string_view trimBlanks(std::string_view text);

/*
 * One row of a plain table: split at commas when the line has one (empty
 * fields kept: "1,,3" is three), else at runs of blanks; each field trimmed.
 * What the means files, the recordings' CSV and thermal tables are made of.
 */
std::vector<std::string_view> splitRow(std::string_view line);

// The rows of a table's text, one at a time: each line trimmed, blank lines
// and '#' comments skipped; number() is the 1-based line of the last one.
class TableRows {
public:
    explicit TableRows(std::string_view text) : text_(text) {}
    bool next(std::string_view& line);
    size_t number() const { return number_; }

private:
    std::string_view text_;
    size_t pos_ = 0;
    size_t number_ = 0;
};

} // namespace accel
