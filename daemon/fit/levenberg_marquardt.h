// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>

#include "fit/model.h"
#include "fit/residual.h"

namespace accel::fit {

struct RefineOptions {
    int maxIterations = 50;
    double tolerance = 1.6e-6;
    // Also converged when an accepted step lowers the cost r^T r by no more
    // than this fraction of it, and the linear model predicted no more
    // either: MINPACK's ftol, for a cost flat along a direction the data do
    // not determine (the gyroscope's).  0, the accelerometer's: off.
    double costTolerance = 0;
};

struct RefineResult {
    CalibrationModel model; // the last iterate (S not yet made positive definite)
    int iterations = 0;     // Gauss-Newton steps computed
    bool converged = false;
    int shortenedSteps = 0; // steps the line search cut below alpha = 1
    int dampedSteps = 0;    // steps that needed Levenberg-Marquardt damping
};

/*
 * Minimises sum_k r_k^2 (see residual.h) from a start, on normalised
 * readings u_k (internal to daemon/fit).
 *
 * Each iteration solves the Gauss-Newton equations J^T J dx = -J^T r, the
 * paper's Eq. 7 with H ~ J^T J, and takes x + alpha dx with alpha from a
 * backtracking (Armijo) line search, the paper's damping coefficient.  Only
 * when no alpha >= 1/16 decreases the cost does it add Levenberg-Marquardt
 * damping mu diag(J^T J), raised tenfold until a step is accepted and
 * lowered again after success; on a well-posed problem mu stays zero and the
 * iteration is plain Gauss-Newton with its quadratic convergence.
 *
 * Stop rule: the paper's Eq. 9 divides by the parameter, which fails for the
 * offsets and cross terms that are near zero (pitfall 7).  Here the step
 * must satisfy |dx_l| < tolerance (|x_l| + 1) for every l, in normalised
 * units: relative for the scale factors (~1), absolute for the rest.
 *
 * The start matters: from an offset outside the data (more than 1 g) the
 * iteration drifts towards S = 0 and stops at the cap, not converged.  The
 * ellipsoid start, or S = I, O = 0, is always inside.
 */
RefineResult refine(std::span<const Vec3> u, const CalibrationModel& start,
                    const RefineOptions& options);

/*
 * The iteration above on any least-squares problem in nine parameters: the
 * accelerometer's (refine()) and the gyroscope's (gyro_fit.cpp) share it,
 * its damping and its stop rule.  A problem gives its normal equations
 * (J^T J, J^T r, r^T r) and its cost r^T r at a point; a virtual call per
 * evaluation keeps the solver compiled once, in levenberg_marquardt.cpp.
 */
class NineParameterProblem {
public:
    virtual ~NineParameterProblem() = default;
    virtual NormalEquations normalEquations(const ModelParameters& x) const = 0;
    virtual double cost(const ModelParameters& x) const = 0;
};

struct MinimiseResult {
    ModelParameters x = ModelParameters::Zero(); // the last iterate
    int iterations = 0;
    bool converged = false;
    int shortenedSteps = 0;
    int dampedSteps = 0;
};

MinimiseResult minimise(const NineParameterProblem& problem, const ModelParameters& start,
                        const RefineOptions& options);

} // namespace accel::fit
