// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <Eigen/Core>

namespace accel {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/*
 * The paper's nine-parameter model (Eq. 2): A = S (V - O).
 *
 * V is the uncalibrated reading (counts x in_accel_scale, m/s^2), O the
 * offset in m/s^2 and S a symmetric positive-definite, dimensionless matrix
 * (three scale factors on the diagonal, three cross-axis terms off it).
 * A static fit only sees |A|, so S is taken symmetric: any rotation R S fits
 * equally well, and the symmetric choice is the one closest to no rotation.
 * The corrected frame is the sensor's own, up to a small rotation.
 */
struct CalibrationModel {
    Mat3 S = Mat3::Identity();
    Vec3 O = Vec3::Zero();

    Vec3 correct(const Vec3& v) const { return S * (v - O); }
};

/*
 * The parameter vector in the paper's order (Eq. 7):
 * x = [Ox Oy Oz Sxx Syy Szz Sxy Sxz Syz].
 */
using ModelParameters = Eigen::Matrix<double, 9, 1>;

ModelParameters toParameters(const CalibrationModel& model);
CalibrationModel fromParameters(const ModelParameters& x);

// True when S is symmetric (to rounding) and all its eigenvalues are > 0.
bool isSymmetricPositiveDefinite(const Mat3& S);

// True when every entry of S and O is finite.
bool isFinite(const CalibrationModel& model);

} // namespace accel
