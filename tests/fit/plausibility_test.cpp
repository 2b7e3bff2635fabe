// SPDX-License-Identifier: LGPL-2.1-or-later
#include <limits>

#include <gtest/gtest.h>

#include "base/units.h"
#include "fit/plausibility.h"

namespace accel {
namespace {

TEST(Fit, PlausibleWithoutFindingsWhenWithinTheDatasheet) {
    CalibrationModel model;
    model.S << 1.02, 0.01, -0.015, //
        0.01, 0.98, 0.005,         //
        -0.015, 0.005, 1.025;
    model.O = Vec3(40, -30, 20) * kMilliG;
    const Plausibility result = checkPlausible(model);
    EXPECT_TRUE(result.ok());
    EXPECT_TRUE(result.warnings.empty());
}

TEST(Fit, PlausibilityWarnsWhenACrossTermIsWeaklyObserved) {
    // The real MPU6050 recording's Sxy (-5.9 %): outside the datasheet, still usable.
    CalibrationModel model;
    model.S(0, 1) = model.S(1, 0) = -0.059;
    const Plausibility result = checkPlausible(model);
    EXPECT_TRUE(result.ok());
    ASSERT_EQ(result.warnings.size(), 1u);
    EXPECT_NE(result.warnings[0].find("Sxy"), std::string::npos) << result.warnings[0];
}

TEST(Fit, PlausibilityWarnsSlightlyOutsideAndRejectsFarOutside) {
    CalibrationModel slightly;
    slightly.S(1, 1) = 1.05;       // 5 % scale
    slightly.O.z() = 80 * kMilliG; // 80 mg offset
    const Plausibility warned = checkPlausible(slightly);
    EXPECT_TRUE(warned.ok());
    EXPECT_EQ(warned.warnings.size(), 2u);

    CalibrationModel far;
    far.S(2, 2) = 1.15;                 // 15 % scale: wrong full-scale setting or units
    far.S(0, 2) = far.S(2, 0) = 0.2;    // 20 % cross-axis
    far.O.x() = 0.4 * kStandardGravity; // 0.4 g offset
    const Plausibility rejected = checkPlausible(far);
    EXPECT_FALSE(rejected.ok());
    EXPECT_EQ(rejected.rejections.size(), 3u);
}

TEST(Fit, PlausibilityRejectsSThatIsNotPositiveDefinite) {
    CalibrationModel model;
    model.S = -Mat3::Identity();
    EXPECT_FALSE(checkPlausible(model).ok());
    model.S = Mat3::Identity();
    model.S(0, 1) = 0.01; // not symmetric
    EXPECT_FALSE(checkPlausible(model).ok());
}

TEST(Fit, PlausibilityRejectsNonFiniteNumbers) {
    CalibrationModel model;
    model.O.y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(checkPlausible(model).ok());
}

TEST(Fit, PlausibilityHonoursCustomLimits) {
    CalibrationModel model;
    model.S(0, 0) = 1.05;
    PlausibilityLimits strict;
    strict.scaleReject = 0.04;
    EXPECT_FALSE(checkPlausible(model, strict).ok());
}

} // namespace
} // namespace accel
