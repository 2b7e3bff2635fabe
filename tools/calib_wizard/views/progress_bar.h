// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

namespace accel::cli {

// "[##########----------]  50%": plain ASCII, so it reads the same on a
// serial console, over ssh and in a log file.
std::string progressBar(double fraction, int width = 30);

} // namespace accel::cli
