// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>

#include "fit/levenberg_marquardt.h"
#include "fit/model.h"

namespace accel::fit {

struct LeaveOneOut {
    double rms = 0;         // RMS of the poses' prediction errors (normalised: x g for m/s^2)
    double max = 0;         // the worst pose's prediction error
    double expectedRms = 0; // referred to a new orientation (see below)
};

/*
 * The honest accuracy estimate with more than nine poses (internal to
 * daemon/fit).  A nine-pose fit interpolates its poses, and with more poses
 * the residual still flatters the fit; refitting without pose k and
 * predicting e_k = |A_k| - g at the pose it never saw measures the error at
 * an orientation the fit did not see.  Each refit starts from the full
 * solution, so it costs a couple of Gauss-Newton steps.
 *
 * rms is the RMS of the e_k, the classic figure; max the largest |e_k|: the
 * pose that disagrees with the others.
 *
 * expectedRms refers the e_k to the orientations a user meets.  The plain
 * RMS overstates them with a good design: each e_k is a prediction by a fit
 * of one pose fewer, at a pose of the design, where the error is largest.  With h_k the
 * leverage of pose k and h the mean leverage of a uniformly random
 * orientation (both from the full fit's Jacobian), a linear model with
 * independent pose errors of variance s^2 has E[e_k^2] = s^2 / (1 - h_k) and
 * an error at a new orientation of variance s^2 (1 + h), hence
 *
 *     expectedRms^2 = (1 + h) mean_k (1 - h_k) e_k^2.
 *
 * On the simulated MPU6050 this is unbiased for offset jumps alone (ratio
 * 0.93 to the held-out error with 18 poses, where the plain RMS is 1.08)
 * and stays conservative for quadratic nonlinearity, which no pose sample
 * reveals fully (1.48; plain 1.66): 1.23 for both together, 1.39 plain.  A
 * pose whose removal leaves the rest unable to determine the parameters
 * (h_k ~ 1) carries no weight, and its e_k shows in max.  With a weak design
 * (few poses beyond nine, a plane without tilts) h is large and the estimate
 * rises above the plain RMS, as the error away from the poses does.
 *
 * With `groups` (an orientation group per pose, see FitOptions::groups) a
 * refit leaves out the whole group of pose k, and h_k is the group's summed
 * leverage: a repeat of the same orientation left in the fit would predict
 * its twin almost exactly.  Groups are visited once each.
 *
 * nullopt with nine poses or fewer (nothing is left to check against), when
 * leaving a group out leaves fewer than nine poses, or when a refit does not
 * yield a finite model.
 */
std::optional<LeaveOneOut> leaveOneOut(std::span<const Vec3> u, const CalibrationModel& solution,
                                       const RefineOptions& options,
                                       std::span<const size_t> groups = {});

} // namespace accel::fit
