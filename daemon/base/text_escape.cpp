// SPDX-License-Identifier: LGPL-2.1-or-later
#include "base/text_escape.h"

#include <fmt/format.h>

namespace accel {

namespace {

bool isC0OrDel(unsigned char c) {
    return c < 0x20 || c == 0x7f;
}

// U+0080-U+009F: 0xC2 followed by 0x80-0x9F.
bool isC1At(std::string_view text, size_t i) {
    return static_cast<unsigned char>(text[i]) == 0xc2 && i + 1 < text.size() &&
           static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
           static_cast<unsigned char>(text[i + 1]) <= 0x9f;
}

} // namespace

bool hasControl(std::string_view text) {
    for (size_t i = 0; i < text.size(); ++i)
        if (isC0OrDel(static_cast<unsigned char>(text[i])) || isC1At(text, i))
            return true;
    return false;
}

std::string escapeControl(std::string_view text) {
    if (!hasControl(text))
        return std::string(text);
    std::string out;
    out.reserve(text.size() + 16);
    for (size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c == '\n')
            out += "\\n";
        else if (c == '\t')
            out += "\\t";
        else if (c == '\r')
            out += "\\r";
        else if (isC0OrDel(c))
            out += fmt::format("\\x{:02x}", c);
        else if (isC1At(text, i))
            out += fmt::format("\\u{:04x}", static_cast<unsigned char>(text[++i]));
        else
            out += static_cast<char>(c);
    }
    return out;
}

} // namespace accel
