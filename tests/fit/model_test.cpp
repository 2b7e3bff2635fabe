// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "fit/model.h"

namespace accel {
namespace {

TEST(Fit, ModelCorrectsAsSTimesVMinusO) {
    CalibrationModel model;
    model.S << 1.01, 0.002, -0.003, //
        0.002, 0.99, 0.001,         //
        -0.003, 0.001, 1.02;
    model.O = Vec3(0.1, -0.2, 0.3);
    const Vec3 v(1, 2, 9.8);
    const Vec3 expected = model.S * (v - model.O);
    EXPECT_TRUE(model.correct(v).isApprox(expected, 1e-15));
}

TEST(Fit, ParametersRoundTripInThePapersOrder) {
    CalibrationModel model;
    model.S << 1, 4, 5, //
        4, 2, 6,        //
        5, 6, 3;
    model.O = Vec3(-1, -2, -3);
    const ModelParameters x = toParameters(model);
    ModelParameters expected;
    expected << -1, -2, -3, 1, 2, 3, 4, 5, 6; // Ox Oy Oz Sxx Syy Szz Sxy Sxz Syz
    EXPECT_EQ(x, expected);
    const CalibrationModel back = fromParameters(x);
    EXPECT_EQ(back.S, model.S);
    EXPECT_EQ(back.O, model.O);
}

TEST(Fit, SymmetricPositiveDefiniteRejectsNegativeIndefiniteAndAsymmetric) {
    EXPECT_TRUE(isSymmetricPositiveDefinite(Mat3::Identity()));
    EXPECT_FALSE(isSymmetricPositiveDefinite(-Mat3::Identity()));
    EXPECT_FALSE(isSymmetricPositiveDefinite(Vec3(1, -1, 1).asDiagonal().toDenseMatrix()));
    Mat3 asymmetric = Mat3::Identity();
    asymmetric(0, 1) = 0.01;
    EXPECT_FALSE(isSymmetricPositiveDefinite(asymmetric));
    Mat3 nan = Mat3::Identity();
    nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(isSymmetricPositiveDefinite(nan));
}

TEST(Fit, IsFiniteFlagsInfinityInTheOffset) {
    CalibrationModel model;
    EXPECT_TRUE(isFinite(model));
    model.O.y() = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(isFinite(model));
}

} // namespace
} // namespace accel
