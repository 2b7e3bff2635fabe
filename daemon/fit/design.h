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
 * Above this a design is rejected as not determining the parameters.  On the
 * realistic simulated sensor (0.5 % FS nonlinearity, 1 degree placement,
 * 1 mg offset jumps) the measured conditioning of nominally singular designs
 * is 220 (tilts in one plane), 340 (no tilt) and 250 (1 degree tilts), with
 * held-out errors of 30-80 mg; 5 degree tilts (23) still reach 4.5 mg and
 * nine random poses (median 56) 6-10 mg.
 */
inline constexpr double kMaxDesignConditioning = 100;

} // namespace accel
