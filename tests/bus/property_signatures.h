// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string_view>

namespace accel {

// The PropertyValue alternative a D-Bus signature is carried in
// (bus/property_table.h): a row whose value is another would put a value of
// the wrong type on the bus.
inline size_t alternativeOf(std::string_view signature) {
    return signature == "s"   ? 0
           : signature == "d" ? 1
           : signature == "b" ? 2
           : signature == "u" ? 3
           : signature == "t" ? 4
                              : 5;
}

} // namespace accel
