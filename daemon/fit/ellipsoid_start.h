// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>

#include "fit/model.h"

namespace accel::fit {

/*
 * Closed-form start for the iteration (internal to daemon/fit).
 *
 * The readings u_k (normalised by g) lie on the ellipsoid
 * (u - o)^T S^2 (u - o) = 1.  Fitting the general quadric
 * u^T M u + b^T u + c = 0 by linear least squares (the smallest
 * eigenvector of the 10 x 10 scatter matrix: the algebraic distance with
 * |theta| = 1) gives the centre o = -M^-1 b / 2 and the shape
 * S^2 = M / (o^T M o - c), whose positive-definite square root is S.
 * With nine exact poses this is the solution itself; with noise it is close
 * enough that Gauss-Newton needs one or two steps.
 *
 * nullopt when the quadric is not an ellipsoid (too few or coplanar points,
 * or noise swamping the shape): the caller then starts from S = I, O = 0.
 */
std::optional<CalibrationModel> ellipsoidStart(std::span<const Vec3> u);

} // namespace accel::fit
