// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/progress_bar.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace accel::cli {

std::string progressBar(double fraction, int width) {
    if (!std::isfinite(fraction))
        fraction = 0;
    fraction = std::clamp(fraction, 0.0, 1.0);
    width = std::max(width, 1);
    int filled = static_cast<int>(std::floor(fraction * width + 1e-9));
    return fmt::format("[{}{}] {:3d}%", std::string(static_cast<size_t>(filled), '#'),
                       std::string(static_cast<size_t>(width - filled), '-'),
                       static_cast<int>(std::floor(fraction * 100 + 1e-9)));
}

} // namespace accel::cli
