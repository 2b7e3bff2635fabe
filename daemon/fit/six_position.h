// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>

#include "fit/model.h"

namespace accel {

/*
 * The classic six-position calibration (paper Table 1 / Eq. 1 without the
 * cross-axis and quadratic terms): per axis, bias = (up + down) / 2 and
 * scale = 2 g / (up - down).  Kept as the baseline the nine-parameter fit is
 * compared against.  model is the same correction as a CalibrationModel:
 * S = diag(scale), O = bias.
 */
struct SixPositionResult {
    Vec3 bias;  // m/s^2
    Vec3 scale; // dimensionless
    CalibrationModel model;
};

/*
 * Finds the six faces among the pose means (one axis within 15 degrees of
 * +-g, chosen from the data, never from labels), and fits the per-axis model.
 * When several poses match a face, the closest to the axis is used.  Returns
 * nullopt when a face is missing or the result is degenerate.
 */
std::optional<SixPositionResult> fitSixPosition(std::span<const Vec3> poseMeans, double gravity);

} // namespace accel
