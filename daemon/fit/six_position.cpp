// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/six_position.h"

#include <array>
#include <cmath>
#include <numbers>

namespace accel {

namespace {

// A face pose has one axis within 15 degrees of the vertical.  Placement by
// hand on a table is good to a few degrees; 15 leaves room and still keeps
// the paper's 20-60 degree tilts out.
const double kFaceCosine = std::cos(15.0 * std::numbers::pi / 180.0);

} // namespace

std::optional<SixPositionResult> fitSixPosition(std::span<const Vec3> poseMeans, double gravity) {
    if (!(std::isfinite(gravity) && gravity > 0))
        return std::nullopt;

    // For each axis and sign (0: +g, 1: -g), the pose closest to that face.
    std::array<std::array<const Vec3*, 2>, 3> faces{};
    std::array<std::array<double, 2>, 3> best{};
    for (const Vec3& v : poseMeans) {
        const double norm = v.norm();
        if (!v.allFinite() || !(norm > 0))
            continue;
        Eigen::Index axis;
        const double cosine = v.cwiseAbs().maxCoeff(&axis) / norm;
        if (cosine < kFaceCosine)
            continue; // a tilt: no use to the per-axis model
        const int side = v[axis] > 0 ? 0 : 1;
        if (cosine > best[axis][side]) {
            best[axis][side] = cosine;
            faces[axis][side] = &v;
        }
    }

    SixPositionResult result;
    for (int axis = 0; axis < 3; ++axis) {
        if (!faces[axis][0] || !faces[axis][1])
            return std::nullopt;
        const double up = (*faces[axis][0])[axis];
        const double down = (*faces[axis][1])[axis];
        // Eq. 1 per axis with only bias and scale: V = O + g / s on the upper
        // face and O - g / s on the lower one.
        result.bias[axis] = (up + down) / 2;
        result.scale[axis] = 2 * gravity / (up - down);
    }
    if (!result.bias.allFinite() || !result.scale.allFinite() || result.scale.minCoeff() <= 0)
        return std::nullopt;

    result.model.S = result.scale.asDiagonal();
    result.model.O = result.bias;
    return result;
}

} // namespace accel
