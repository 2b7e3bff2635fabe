// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "base/result.h"
#include "fit/design.h"
#include "fit/gravity.h"
#include "fit/model.h"

namespace accel {

// Above this many poses leave-one-out is skipped even when asked for: those are raw samples.
inline constexpr size_t kMaxLeaveOneOutPoses = 1000;

struct FitOptions {
    double gravity = kStandardGravity; // local g, m/s^2; callers should pass the local value
    int maxIterations = 50;
    // Stop rule (paper Eq. 9, made safe near zero): stop when every parameter
    // step |dx_l| < tolerance * (|x_l| + 1), x in the normalised units.
    double tolerance = 1.6e-6;
    // Leave-one-out refits, one per pose, when 9 < poses <= kMaxLeaveOneOutPoses.
    // Turn off for fits on raw samples, where it would cost a fit per sample.
    bool leaveOneOut = true;
    // Designs whose normalised Jacobian is worse conditioned than this are
    // rejected: the data would not determine all nine parameters.
    double maxConditioning = kMaxDesignConditioning;
    // Orientation group of each pose (same size as the poses, or empty: each
    // pose its own).  Leave-one-out leaves a whole group out: predicting a
    // pose from a fit that still holds its repeat would flatter the fit.
    std::vector<size_t> groups;
};

struct FitResult {
    CalibrationModel model;
    int iterations = 0;
    bool converged = false;
    double residualRms = 0;        // m/s^2, RMS of |A_k| - g over the poses used
    std::vector<double> residuals; // per pose, |A_k| - g, m/s^2
    double conditioning = 0;       // condition number of the normalised Jacobian at the solution
    // m/s^2, only when poses > 9 (fit/leave_one_out.h): the RMS and largest
    // error predicting each pose from the others, and from them the expected
    // RMS error at an orientation the fit never saw.
    std::optional<double> leaveOneOutRms, leaveOneOutMax, leaveOneOutExpectedRms;
};

/*
 * Fits S and O to static pose means (m/s^2), each a reading whose true
 * specific force has magnitude options.gravity.  Pose labels play no part:
 * only the readings are used.  Needs at least nine poses spanning the nine
 * parameters.  Fails with -EINVAL on too few poses, non-finite input or
 * options, a design that does not determine the parameters (conditioning
 * above options.maxConditioning) or a singular result.  When the iteration
 * cap is reached first, the last iterate is returned with converged = false:
 * callers must not store such a model.  The returned S is always symmetric
 * positive definite (-S, or S with an eigenvalue's sign flipped, fit equally
 * well; the positive-definite one is the physical one).
 */
Result<FitResult> fitCalibration(std::span<const Vec3> poseMeans, const FitOptions& options);

} // namespace accel
