// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/drift_trail.h"

#include <cmath>

namespace accel {

void DriftTrail::record(uint64_t atUs, double rmsMg) {
    if (!std::isfinite(rmsMg) || (!points_.empty() && points_.back().rmsMg == rmsMg))
        return;
    if (points_.size() >= kMaxPoints) {
        // Keep points 0, 2, 4, ...: the first stays, the span stays whole.
        size_t kept = 0;
        for (size_t i = 0; i < points_.size(); i += 2)
            points_[kept++] = points_[i];
        points_.resize(kept);
    }
    points_.push_back({atUs, rmsMg});
}

} // namespace accel
