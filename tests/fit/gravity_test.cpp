// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>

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

// Issue 13: one rule for g, whatever gives it.
TEST(Fit, GravityHasOneRangeForValuesAndLocations) {
    EXPECT_TRUE(Gravity::fromValue(9.7915));
    for (double bad : {9.5, 9.0, 10.4, 0.0, 1.0, 98.0665, std::nan("")}) {
        const auto g = Gravity::fromValue(bad);
        ASSERT_FALSE(g) << bad;
        EXPECT_EQ(g.error().kind, ErrorKind::InvalidArgs);
        EXPECT_NE(g.error().message.find("9.7-9.9 m/s^2"), std::string::npos) << g.error().message;
    }
    const auto mendoza = Gravity::fromLocation(-32.89, 750);
    ASSERT_TRUE(mendoza);
    EXPECT_EQ(mendoza->source(), Gravity::Source::Location);
    EXPECT_DOUBLE_EQ(mendoza->value(), normalGravity(-32.89, 750));
    EXPECT_FALSE(Gravity::fromLocation(91, 0));
    EXPECT_FALSE(Gravity::fromLocation(45, 20000));
    // The extremes of the accepted location are inside the value range.
    for (double latitude : {0.0, 90.0})
        for (double altitude : {kMinAltitudeM, kMaxAltitudeM})
            EXPECT_TRUE(Gravity::fromLocation(latitude, altitude)) << latitude << " " << altitude;
}

TEST(Fit, GravitySettingResolvesByTheOneRule) {
    EXPECT_FALSE(GravitySetting{}.given());
    EXPECT_FALSE(*GravitySetting{}.resolve());
    const auto value = GravitySetting{.value = 9.8}.resolve();
    ASSERT_TRUE(value && *value);
    EXPECT_EQ((*value)->value(), 9.8);
    EXPECT_EQ((*value)->source(), Gravity::Source::Value);
    // The value wins over a location (accelcald.conf's documented rule).
    EXPECT_EQ((*GravitySetting{.value = 9.8, .latitudeDeg = 45.0}.resolve())->value(), 9.8);
    const auto location = GravitySetting{.latitudeDeg = 45.0, .altitudeM = 100.0}.resolve();
    ASSERT_TRUE(location && *location);
    EXPECT_DOUBLE_EQ((*location)->value(), normalGravity(45, 100));
    EXPECT_EQ((*location)->source(), Gravity::Source::Location);
    EXPECT_FALSE(GravitySetting{.value = 9.5}.resolve());
    EXPECT_FALSE(GravitySetting{.latitudeDeg = 91.0}.resolve());
    // An altitude alone gives no g, but is still checked.
    EXPECT_FALSE(*GravitySetting{.altitudeM = 100.0}.resolve());
    EXPECT_FALSE(GravitySetting{.altitudeM = 20000.0}.resolve());
}

} // namespace
} // namespace accel
