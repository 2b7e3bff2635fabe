// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/model.h"

#include <Eigen/Eigenvalues>

namespace accel {

ModelParameters toParameters(const CalibrationModel& model) {
    ModelParameters x;
    x << model.O.x(), model.O.y(), model.O.z(), model.S(0, 0), model.S(1, 1), model.S(2, 2),
        model.S(0, 1), model.S(0, 2), model.S(1, 2);
    return x;
}

CalibrationModel fromParameters(const ModelParameters& x) {
    CalibrationModel model;
    model.O = x.head<3>();
    model.S << x[3], x[6], x[7], //
        x[6], x[4], x[8],        //
        x[7], x[8], x[5];
    return model;
}

bool isFinite(const CalibrationModel& model) {
    return model.S.allFinite() && model.O.allFinite();
}

bool isSymmetricPositiveDefinite(const Mat3& S) {
    if (!S.allFinite())
        return false;
    // Symmetric up to rounding of a value read back from text.
    const double tolerance = 1e-12 * (S.cwiseAbs().maxCoeff() + 1);
    if (((S - S.transpose()).cwiseAbs().array() > tolerance).any())
        return false;
    const Eigen::SelfAdjointEigenSolver<Mat3> eigen(S, Eigen::EigenvaluesOnly);
    return eigen.info() == Eigen::Success && eigen.eigenvalues().minCoeff() > 0;
}

} // namespace accel
