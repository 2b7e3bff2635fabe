// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/residual.h"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace accel::fit {

double residual(const CalibrationModel& model, const Vec3& u) {
    return model.correct(u).norm() - 1.0;
}

double residualAndGradient(const CalibrationModel& model, const Vec3& u, Row& gradient) {
    const Vec3 w = u - model.O;
    const Vec3 a = model.S * w;
    const double norm = a.norm();
    // |a| = 0 only for a reading at the offset itself: no direction, no gradient.
    const Vec3 n = norm > 0 ? Vec3(a / norm) : Vec3::Zero();

    // d|a|/do = -n^T S; d|a|/dS_ij for the symmetric S: n_i w_j + n_j w_i (i != j).
    gradient.head<3>() = -(model.S * n).transpose(); // S symmetric: n^T S = (S n)^T
    gradient[3] = n.x() * w.x();
    gradient[4] = n.y() * w.y();
    gradient[5] = n.z() * w.z();
    gradient[6] = n.x() * w.y() + n.y() * w.x();
    gradient[7] = n.x() * w.z() + n.z() * w.x();
    gradient[8] = n.y() * w.z() + n.z() * w.y();
    return norm - 1.0;
}

double cost(const CalibrationModel& model, std::span<const Vec3> u) {
    double sum = 0;
    for (const Vec3& v : u) {
        const double r = residual(model, v);
        sum += r * r;
    }
    return sum;
}

NormalEquations normalEquations(const CalibrationModel& model, std::span<const Vec3> u) {
    NormalEquations equations;
    Row row;
    for (const Vec3& v : u) {
        const double r = residualAndGradient(model, v, row);
        equations.jtj.noalias() += row.transpose() * row;
        equations.jtr += row.transpose() * r;
        equations.cost += r * r;
    }
    return equations;
}

double conditionNumber(const Hessian& jtj) {
    const Eigen::SelfAdjointEigenSolver<Hessian> eigen(jtj, Eigen::EigenvaluesOnly);
    if (eigen.info() != Eigen::Success)
        return std::numeric_limits<double>::infinity();
    const double largest = eigen.eigenvalues()[8];
    const double smallest = eigen.eigenvalues()[0];
    // Eigenvalues of J^T J below eps * largest are rounding noise: rank deficient.
    if (!(largest > 0) || smallest <= largest * 1e-15)
        return std::numeric_limits<double>::infinity();
    return std::sqrt(largest / smallest);
}

} // namespace accel::fit
