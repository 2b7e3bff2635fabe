// SPDX-License-Identifier: LGPL-2.1-or-later
#include "base/units.h"

#include <cctype>

#include <fmt/format.h>

namespace accel {

std::string formatMilliG(double metresPerSecond2) {
    return fmt::format("{:.2f} mg", toMilliG(metresPerSecond2));
}

std::string axisName(int index, double sign) {
    const char letter =
        static_cast<char>(std::toupper(static_cast<unsigned char>(kAxisName[index][0])));
    return std::string(sign < 0 ? "-" : "+") + letter;
}

} // namespace accel
