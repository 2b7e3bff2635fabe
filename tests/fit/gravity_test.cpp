// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "fit/gravity.h"

namespace accel {
namespace {

// WGS-84 (NIMA TR8350.2) normal gravity on the ellipsoid.
TEST(Fit, NormalGravityMatchesWgs84AtEquatorAndPoles) {
    EXPECT_NEAR(normalGravity(0, 0), 9.7803253359, 1e-10);
    EXPECT_NEAR(normalGravity(90, 0), 9.8321849378, 1e-9);
    EXPECT_NEAR(normalGravity(-90, 0), 9.8321849378, 1e-9);
}

TEST(Fit, NormalGravityAgreesWithGrs80AtMidLatitude) {
    // GRS80's normal gravity at 45 degrees is 9.8061992025 m/s^2 (Moritz,
    // Geodetic Reference System 1980); WGS-84's ellipsoid differs from it by
    // about 1.4e-6 m/s^2 there.
    EXPECT_NEAR(normalGravity(45, 0), 9.8061992025, 2e-6);
    EXPECT_LT(normalGravity(45, 0), 9.8061992025);
    EXPECT_DOUBLE_EQ(normalGravity(30, 100), normalGravity(-30, 100));
}

TEST(Fit, NormalGravityFallsByTheFreeAirGradientWithHeight) {
    const double gradient = (normalGravity(45, 1000) - normalGravity(45, 0)) / 1000;
    EXPECT_NEAR(gradient, -3.086e-6, 0.003e-6);
    // Chongqing (29.6 N, ~250 m), the paper's site: its Table 4 norms average 9.792.
    EXPECT_NEAR(normalGravity(29.6, 250), 9.7923, 0.0005);
}

} // namespace
} // namespace accel
