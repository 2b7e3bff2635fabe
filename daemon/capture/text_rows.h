// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string>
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

/*
 * The lines of a text, each trimmed, with their 1-based numbers: from
 * memory, or from a file descriptor read a block at a time as the lines are
 * taken (issue 26: a recording's text is never held whole, only the line at
 * hand).  A line is valid until the next call.  Blank lines, and with
 * `comments` lines starting with '#', are skipped.  From a file, a line
 * longer than kMaxTextLine or a failed read ends the lines with error() set.
 */
class TextLines {
public:
    static constexpr size_t kMaxTextLine = 1u << 20;

    explicit TextLines(std::string_view text, bool comments = false)
        : text_(text), comments_(comments) {}
    explicit TextLines(int fd, bool comments = false) : fd_(fd), comments_(comments) {}

    bool next(std::string_view& line);
    // The last line again on the next call (one line of look-ahead).
    void unread() { again_ = true; }
    size_t number() const { return number_; }
    // Why the lines ended early ("" when the text simply ended).
    const std::string& error() const { return error_; }

private:
    bool nextRaw(std::string_view& line);
    bool fill();

    std::string_view text_;
    int fd_ = -1;
    bool comments_;
    std::string buffer_; // from a file: what was read and not yet taken
    size_t pos_ = 0;
    bool eof_ = false;
    bool again_ = false;
    std::string_view last_;
    size_t number_ = 0;
    std::string error_;
};

// The rows of a table: TextLines with '#' comments skipped.
class TableRows : public TextLines {
public:
    explicit TableRows(std::string_view text) : TextLines(text, true) {}
    explicit TableRows(int fd) : TextLines(fd, true) {}
};

} // namespace accel
