// SPDX-License-Identifier: LGPL-2.1-or-later
#include "metrics/drift_axes.h"

namespace accel {

namespace {

constexpr double kFaceCosine = 0.906; // cos 25°

} // namespace

std::array<std::optional<double>, 3> driftPerAxis(std::span<const RestError> rests) {
    std::array<std::optional<double>, 3> axes;
    for (size_t k = 0; k < 3; ++k) {
        double sum[2] = {0, 0}; // + face, - face
        int count[2] = {0, 0};
        for (const RestError& rest : rests) {
            const double along = rest.direction[k];
            if (along >= kFaceCosine || along <= -kFaceCosine) {
                const int face = along > 0 ? 0 : 1;
                sum[face] += rest.errorMps2;
                ++count[face];
            }
        }
        if (count[0] > 0 && count[1] > 0)
            axes[k] = (sum[0] / count[0] - sum[1] / count[1]) / 2;
        else if (count[0] > 0)
            axes[k] = sum[0] / count[0];
        else if (count[1] > 0)
            axes[k] = -sum[1] / count[1];
    }
    return axes;
}

} // namespace accel
