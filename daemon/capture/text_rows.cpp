// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/text_rows.h"

#include <cctype>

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

bool TableRows::next(std::string_view& line) {
    while (pos_ < text_.size()) {
        size_t end = text_.find('\n', pos_);
        if (end == std::string_view::npos)
            end = text_.size();
        line = trimBlanks(text_.substr(pos_, end - pos_));
        pos_ = end + 1;
        ++number_;
        if (!line.empty() && line.front() != '#')
            return true;
    }
    return false;
}

} // namespace accel
