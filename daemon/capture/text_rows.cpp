// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/text_rows.h"

#include <cctype>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <unistd.h>

namespace accel {

std::string_view trimBlanks(std::string_view text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
        text.remove_prefix(1);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
        text.remove_suffix(1);
    return text;
}

std::vector<std::string_view> splitRow(std::string_view line) {
    std::vector<std::string_view> fields;
    const bool comma = line.find(',') != std::string_view::npos;
    size_t pos = 0;
    while (pos <= line.size()) {
        size_t next = comma ? line.find(',', pos) : line.find_first_of(" \t", pos);
        if (next == std::string_view::npos)
            next = line.size();
        const std::string_view field = trimBlanks(line.substr(pos, next - pos));
        if (comma || !field.empty())
            fields.push_back(field);
        pos = next + 1;
    }
    return fields;
}

bool TextLines::next(std::string_view& line) {
    if (again_) {
        again_ = false;
        line = last_;
        return true;
    }
    while (nextRaw(line)) {
        ++number_;
        line = trimBlanks(line);
        if (!line.empty() && !(comments_ && line.front() == '#')) {
            last_ = line;
            return true;
        }
    }
    return false;
}

// The next line, untrimmed and without its '\n'.
bool TextLines::nextRaw(std::string_view& line) {
    if (fd_ < 0) {
        if (pos_ >= text_.size())
            return false;
        const size_t end = std::min(text_.find('\n', pos_), text_.size());
        line = text_.substr(pos_, end - pos_);
        pos_ = end + 1;
        return true;
    }
    while (true) {
        const size_t end = buffer_.find('\n', pos_);
        if (end != std::string::npos) {
            line = std::string_view(buffer_).substr(pos_, end - pos_);
            pos_ = end + 1;
            return true;
        }
        if (eof_) {
            if (pos_ >= buffer_.size())
                return false;
            line = std::string_view(buffer_).substr(pos_); // the last line, unterminated
            pos_ = buffer_.size();
            return true;
        }
        if (buffer_.size() - pos_ > kMaxTextLine) {
            error_ = fmt::format("line {} is longer than {} KiB", number_ + 1, kMaxTextLine >> 10);
            return false;
        }
        if (!fill())
            return false;
    }
}

// Drops what was taken and appends the next block of the file.
bool TextLines::fill() {
    buffer_.erase(0, pos_);
    pos_ = 0;
    char block[65536];
    while (true) {
        const ssize_t n = ::read(fd_, block, sizeof(block));
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            error_ = fmt::format("read failed: {}", std::strerror(errno));
            return false;
        }
        if (n == 0)
            eof_ = true;
        buffer_.append(block, static_cast<size_t>(n));
        return true;
    }
}

} // namespace accel
