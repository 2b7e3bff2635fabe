// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/ellipsoid_start.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace accel::fit {

namespace {

using Quadric = Eigen::Matrix<double, 10, 1>;
using Scatter = Eigen::Matrix<double, 10, 10>;

// Monomials of the quadric in the order [xx yy zz xy xz yz x y z 1].
Quadric monomials(const Vec3& u) {
    Quadric d;
    d << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2 * u.x() * u.y(), 2 * u.x() * u.z(),
        2 * u.y() * u.z(), 2 * u.x(), 2 * u.y(), 2 * u.z(), 1.0;
    return d;
}

} // namespace

std::optional<CalibrationModel> ellipsoidStart(std::span<const Vec3> u) {
    if (u.size() < 9)
        return std::nullopt;

    Scatter scatter = Scatter::Zero();
    for (const Vec3& v : u) {
        const Quadric d = monomials(v);
        scatter.noalias() += d * d.transpose();
    }

    const Eigen::SelfAdjointEigenSolver<Scatter> eigen(scatter);
    if (eigen.info() != Eigen::Success)
        return std::nullopt;
    // Two (near) null vectors: the points lie on a family of quadrics, e.g.
    // all in a few planes.  The shape is then not determined.
    const auto& values = eigen.eigenvalues();
    if (values[1] <= 1e-12 * values[9])
        return std::nullopt;
    const Quadric theta = eigen.eigenvectors().col(0);

    Mat3 M;
    M << theta[0], theta[3], theta[4], //
        theta[3], theta[1], theta[5],  //
        theta[4], theta[5], theta[2];
    const Vec3 b = 2 * theta.segment<3>(6);
    const double c = theta[9];

    // The quadric is defined up to sign: make M positive definite if it can be.
    const Eigen::SelfAdjointEigenSolver<Mat3> shape(M);
    if (shape.info() != Eigen::Success)
        return std::nullopt;
    double sign = 1;
    if (shape.eigenvalues().maxCoeff() < 0)
        sign = -1;
    M *= sign;
    if ((sign * shape.eigenvalues()).minCoeff() <= 0)
        return std::nullopt; // a hyperboloid or paraboloid: not an ellipsoid

    const Eigen::LDLT<Mat3> ldlt(M);
    CalibrationModel model;
    model.O = -0.5 * ldlt.solve(sign * b);
    const double k = model.O.dot(M * model.O) - sign * c;
    if (!(k > 0) || !std::isfinite(k))
        return std::nullopt;

    const Eigen::SelfAdjointEigenSolver<Mat3> square(M / k);
    model.S = square.operatorSqrt();
    if (!isFinite(model) || !isSymmetricPositiveDefinite(model.S))
        return std::nullopt;
    return model;
}

} // namespace accel::fit
