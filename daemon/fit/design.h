// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>

#include "fit/model.h"

namespace accel {

/*
 * Condition number (largest / smallest singular value) of the fit's
 * normalised Jacobian (see residual.h) at the nominal model (S = I, O = 0)
 * for poses whose specific force points along the given directions (any
 * length; normalised here): the conditioning an ideal sensor would give,
 * known before any data is taken.  For the paper's nine poses (six faces +
 * three tilts in three planes) it is 3.6 at 40 degree tilts, 5.1 at 20 and 60,
 * 17 at 5, 82 at 1; nine random poses have a median of 56.  +infinity when the
 * design cannot determine the nine parameters: fewer than nine poses, no
 * tilt, or all tilts in one plane.
 *
 * (The calibration notes' "about 13" is the same Jacobian with O in m/s^2
 * against a residual in g: its offset columns are g times smaller, so that
 * figure mostly measures the choice of units and barely moves with the tilt.)
 */
double designConditioning(std::span<const Vec3> directions);

/*
 * Above this the data cannot determine the nine parameters to any useful
 * precision, and the fit refuses.  It is a safety net for degenerate data,
 * not the pose-design check: nominally singular designs measure finite on a
 * real or realistic sensor, because hand placement and the sensor's own
 * cross-axis terms add a little of the missing geometry.  The limit sits
 * above what a real recording with tilts in two planes only measures and
 * still fits well (the figures: docs/calibration.md, "The limits,
 * measured").  Screening the design by its
 * geometry (daemon/capture) rejects one-plane and missing tilts before this.
 */
inline constexpr double kMaxDesignConditioning = 1000;

/*
 * Above this some parameter is only weakly observed (the paper's design is
 * 3.6-5.1, 5 degree tilts about 20, nine random poses a median of 56): worth
 * a warning and, with more than nine poses, a look at the leave-one-out error.
 */
inline constexpr double kWellConditionedDesign = 30;

} // namespace accel
