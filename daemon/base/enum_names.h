// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace accel {

/*
 * The names of an enum's values, written once as a table: one row a value,
 * read both ways.  A value the table lacks (a cast from a bad integer) gets
 * the first row's name, so put the fallback first.
 */
template <typename Enum>
struct EnumName {
    Enum value;
    const char* name;
};

template <typename Enum, std::size_t N>
constexpr const char* enumName(const EnumName<Enum> (&table)[N], Enum value) {
    for (const EnumName<Enum>& row : table)
        if (row.value == value)
            return row.name;
    return table[0].name;
}

template <typename Enum, std::size_t N>
constexpr std::optional<Enum> enumFromName(const EnumName<Enum> (&table)[N],
                                           std::string_view name) {
    for (const EnumName<Enum>& row : table)
        if (name == row.name)
            return row.value;
    return std::nullopt;
}

} // namespace accel
