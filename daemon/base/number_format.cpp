// SPDX-License-Identifier: LGPL-2.1-or-later
#include "base/number_format.h"

#include <array>
#include <charconv>
#include <cmath>

namespace accel {

namespace {

std::string_view trim(std::string_view text) {
    constexpr std::string_view blanks = " \t\r\n";
    const auto first = text.find_first_not_of(blanks);
    if (first == std::string_view::npos)
        return {};
    const auto last = text.find_last_not_of(blanks);
    return text.substr(first, last - first + 1);
}

} // namespace

void appendDouble(std::string& out, double value) {
    if (std::isnan(value)) {
        out += "nan";
        return;
    }
    if (std::isinf(value)) {
        out += value < 0 ? "-inf" : "inf";
        return;
    }
    std::array<char, 32> buffer;
    auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    // 32 bytes always hold the shortest round-trip form of a double.
    out.append(buffer.data(), ec == std::errc() ? end : buffer.data());
}

std::string formatDouble(double value) {
    std::string text;
    appendDouble(text, value);
    return text;
}

std::optional<double> parseDouble(std::string_view text, bool allowNonFinite) {
    text = trim(text);
    if (text.empty())
        return std::nullopt;
    // from_chars does not accept a leading '+', which people do write.
    if (text.front() == '+')
        text.remove_prefix(1);
    double value = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size())
        return std::nullopt;
    if (!allowNonFinite && !std::isfinite(value))
        return std::nullopt;
    return value;
}

std::optional<long long> parseInteger(std::string_view text) {
    text = trim(text);
    if (!text.empty() && text.front() == '+')
        text.remove_prefix(1);
    long long value = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size())
        return std::nullopt;
    return value;
}

} // namespace accel
