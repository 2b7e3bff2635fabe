// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>

#include <Eigen/Core>

#include "fit/model.h"

/*
 * The fit's normalised least-squares problem (internal to daemon/fit).
 *
 * Readings are divided by g, so u_k = V_k / g has unit length for an ideal
 * sensor and the parameters x = [O/g, S] are all O(1): the Jacobian's
 * columns then have comparable size and its conditioning describes the pose
 * design, not the units.  (In raw counts with S0 = I, cond(H) reaches 1e15.)
 *
 * The residual of pose k is r_k = |S (u_k - o)| - 1, the normalised form of
 * |A_k| - g.  The paper's e_k^2 = |A_k|^2 - g^2 (Eq. 5) has the same zeros
 * and, near the solution, is (|A_k| + g) r_k ~ 2 g r_k: the same minimiser
 * up to a weight that is constant to the size of the errors.  r_k is kept
 * because it is in the units users read (m/s^2 after multiplying by g).
 */
namespace accel::fit {

using Row = Eigen::Matrix<double, 1, 9>;
using Hessian = Eigen::Matrix<double, 9, 9>;

// r_k for one normalised reading.
double residual(const CalibrationModel& model, const Vec3& u);

// r_k and its gradient with respect to x (paper order, see toParameters()).
double residualAndGradient(const CalibrationModel& model, const Vec3& u, Row& gradient);

// Sum of squared residuals over all readings.
double cost(const CalibrationModel& model, std::span<const Vec3> u);

/*
 * Gauss-Newton normal equations, accumulated pose by pose so that a fit on
 * tens of thousands of raw samples needs no N x 9 Jacobian in memory.
 */
struct NormalEquations {
    Hessian jtj = Hessian::Zero();                 // J^T J
    ModelParameters jtr = ModelParameters::Zero(); // J^T r
    double cost = 0;                               // r^T r
};

NormalEquations normalEquations(const CalibrationModel& model, std::span<const Vec3> u);

/*
 * Condition number of J from the eigenvalues of J^T J (cond(J) is the square
 * root of cond(J^T J)).  +infinity when J is rank deficient to working
 * precision.  Accurate to ~1e7, well beyond any design worth fitting.
 */
double conditionNumber(const Hessian& jtj);

} // namespace accel::fit
