// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>

#include <gtest/gtest.h>

#include "base/units.h"
#include "commands/gravity_choice.h"

namespace accel::cli {
namespace {

TEST(GravityChoice, SaysWhereTheGComesFrom) {
    GravitySetting g;
    g.value = 9.8123;
    EXPECT_EQ(describeGravity(gravityFromOptions(g)), "Gravity: 9.81230 m/s^2, from --g.");
    GravitySetting place;
    place.latitudeDeg = 45;
    place.altitudeM = 100;
    GravityChoice located = gravityFromOptions(place);
    EXPECT_NEAR(located.value, 9.80589, 2e-5);
    EXPECT_EQ(describeGravity(located),
              "Gravity: 9.80589 m/s^2, from --latitude 45 --altitude 100 (WGS-84 normal "
              "gravity).");
    EXPECT_EQ(located.request, place); // Start is given the location itself

    auto config = gravityFromConfig(9.79, "value");
    ASSERT_TRUE(config);
    EXPECT_FALSE(config->request.given()); // the daemon applies its own
    EXPECT_EQ(describeGravity(*config),
              "Gravity: 9.79000 m/s^2, from accelcald's configuration (gravity).");
    EXPECT_EQ(describeGravity(*gravityFromConfig(9.80589, "location")),
              "Gravity: 9.80589 m/s^2, from accelcald's configuration (latitude/altitude).");
    EXPECT_FALSE(gravityFromConfig(kStandardGravity, "standard"));
    EXPECT_FALSE(gravityFromConfig(42, "value")); // a daemon's nonsense is not shown as g

    GravityChoice standard = gravityFromOptions({});
    standard.whyNotAsked = "--yes asks nothing";
    EXPECT_EQ(describeGravity(standard),
              "Gravity: 9.80665 m/s^2, the standard value: none is set with --g, --latitude or "
              "in accelcald.conf, and --yes asks nothing. Local g differs from it by up to "
              "0.3 % (about 3 mg), which this calibration will carry; give --latitude or --g "
              "for a better one.");
}

TEST(GravityChoice, AnswerIsAGOrALatitudeWithAnOptionalAltitude) {
    auto g = parseGravityAnswer(" 9.8123 ");
    ASSERT_TRUE(g && *g);
    EXPECT_EQ((*g)->value, 9.8123);
    auto place = parseGravityAnswer("48.1 520");
    ASSERT_TRUE(place && *place);
    EXPECT_EQ((*place)->latitudeDeg, 48.1);
    EXPECT_EQ((*place)->altitudeM, 520);
    EXPECT_FALSE((*place)->value);
    auto latitude = parseGravityAnswer("-33.9");
    ASSERT_TRUE(latitude && *latitude);
    EXPECT_EQ((*latitude)->latitudeDeg, -33.9);
    EXPECT_FALSE((*latitude)->altitudeM);
    // A latitude between 9.7 and 9.9 degrees is told apart by its altitude.
    auto tropic = parseGravityAnswer("9.8, 0");
    ASSERT_TRUE(tropic && *tropic);
    EXPECT_EQ((*tropic)->latitudeDeg, 9.8);
    // Nothing: the standard value.
    auto none = parseGravityAnswer("");
    ASSERT_TRUE(none);
    EXPECT_FALSE(*none);

    for (const char* bad : {"abc", "95", "48 20000", "1 2 3", "nan", "9.8x"}) {
        auto r = parseGravityAnswer(bad);
        ASSERT_FALSE(r) << bad;
        EXPECT_NE(r.error().find("enter a g from 9.7 to 9.9 m/s^2, a latitude from -90 to 90 "
                                 "degrees with an optional altitude in metres, or nothing for "
                                 "the standard 9.80665"),
                  std::string::npos)
            << r.error();
    }
    EXPECT_EQ(parseGravityAnswer("abc").error().substr(0, 23), "'abc' is not understood");
    // What is echoed is escaped.
    EXPECT_NE(parseGravityAnswer("\x1b[2J").error().find("'\\x1b[2J'"), std::string::npos);
}

} // namespace
} // namespace accel::cli
