// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/property_table.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "base/text_escape.h"

namespace accel {

namespace {

bool sameDouble(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

// The length of the UTF-8 sequence at `s` (valid, shortest form, no
// surrogates), or 0 when it is not one.
size_t utf8Length(std::string_view s) {
    const auto byte = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
    const unsigned char lead = byte(0);
    size_t length;
    unsigned min;
    if (lead < 0x80)
        return 1;
    if (lead >= 0xc2 && lead <= 0xdf)
        length = 2, min = 0x80;
    else if (lead >= 0xe0 && lead <= 0xef)
        length = 3, min = 0x800;
    else if (lead >= 0xf0 && lead <= 0xf4)
        length = 4, min = 0x10000;
    else
        return 0;
    if (s.size() < length)
        return 0;
    unsigned cp = lead & (0x7f >> length);
    for (size_t i = 1; i < length; ++i) {
        if ((byte(i) & 0xc0) != 0x80)
            return 0;
        cp = cp << 6 | (byte(i) & 0x3f);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
    return length;
}

} // namespace

bool samePropertyValue(const PropertyValue& a, const PropertyValue& b) {
    if (a.index() != b.index())
        return false;
    return std::visit(
        [&b](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            const T& y = std::get<T>(b);
            if constexpr (std::is_same_v<T, double>)
                return sameDouble(x, y);
            else if constexpr (std::is_same_v<T, std::span<const double>>)
                return std::ranges::equal(x, y, sameDouble);
            else
                return x == y;
        },
        a);
}

int appendPropertyValue(sd_bus_message* reply, const PropertyValue& value) {
    struct Append {
        sd_bus_message* m;
        int operator()(const std::string& v) const {
            return sd_bus_message_append(m, "s", v.c_str());
        }
        int operator()(double v) const { return sd_bus_message_append(m, "d", v); }
        int operator()(bool v) const { return sd_bus_message_append(m, "b", int(v)); }
        int operator()(uint32_t v) const { return sd_bus_message_append(m, "u", v); }
        int operator()(uint64_t v) const { return sd_bus_message_append(m, "t", v); }
        int operator()(std::span<const double> v) const {
            return sd_bus_message_append_array(m, 'd', v.data(), v.size_bytes());
        }
    };
    return std::visit(Append{reply}, value);
}

std::string busSafeText(std::string_view text) {
    const std::string escaped = escapeControl(text);
    std::string out;
    out.reserve(escaped.size());
    for (std::string_view rest = escaped; !rest.empty();) {
        const size_t n = utf8Length(rest);
        if (n == 0) {
            out += "\xef\xbf\xbd"; // U+FFFD REPLACEMENT CHARACTER
            rest.remove_prefix(1);
        } else {
            out.append(rest.substr(0, n));
            rest.remove_prefix(n);
        }
    }
    return out;
}

} // namespace accel
