// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>

#include "fit/levenberg_marquardt.h"
#include "fit/model.h"

namespace accel::fit {

struct LeaveOneOut {
    double rms = 0; // normalised (x g for m/s^2)
    double max = 0;
};

/*
 * The honest accuracy estimate with more than nine poses (internal to
 * daemon/fit).  A nine-pose fit interpolates its poses, and with more poses
 * the residual still flatters the fit; refitting without pose k and
 * predicting | |A_k| - g | at the pose it never saw measures the error at a
 * new orientation.  Each refit starts from the full solution, so it costs a
 * couple of Gauss-Newton steps.  A pose whose removal leaves the rest unable
 * to determine the parameters gets whatever the refit predicts: large, and
 * rightly so, since such a pose is not checked by the others.
 *
 * nullopt with nine poses or fewer (nothing is left to check against), or
 * when a refit does not yield a finite model.
 */
std::optional<LeaveOneOut> leaveOneOut(std::span<const Vec3> u, const CalibrationModel& solution,
                                       const RefineOptions& options);

} // namespace accel::fit
