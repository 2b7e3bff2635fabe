// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>

#include "fit/model.h"

namespace accel {

/*
 * Condition number (largest / smallest singular value) of the fit's
 * normalised Jacobian at the nominal model (S = I, O = 0) for poses whose
 * specific force points along the given directions (any length; normalised
 * here).  About 13 for the paper's nine poses with 20-60 degree tilts in
 * three planes; +infinity when the design cannot determine the nine
 * parameters (fewer than nine poses, no tilt, tilts in one plane).
 */
double designConditioning(std::span<const Vec3> directions);

// Above this, a design is treated as not spanning the parameters.
inline constexpr double kMaxDesignConditioning = 1e6;

} // namespace accel
