// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fit/design.h"
#include "support/held_out.h"
#include "support/pose_designs.h"

namespace accel {
namespace {

TEST(Fit, DesignConditioningIsSmallForThePapersNinePoses) {
    for (const double tilt : {20.0, 40.0, 60.0}) {
        const double c = designConditioning(test::nominalDesign(9, tilt));
        EXPECT_GT(c, 3) << tilt;
        EXPECT_LT(c, 6) << tilt;
    }
    EXPECT_LT(designConditioning(test::nominalDesign(12)),
              designConditioning(test::nominalDesign(9)));
    EXPECT_LT(designConditioning(test::nominalDesign(18)),
              designConditioning(test::nominalDesign(12)));
}

TEST(Fit, DesignConditioningGrowsAsTiltsApproachAFace) {
    const double five = designConditioning(test::nominalDesign(9, 5));
    const double one = designConditioning(test::nominalDesign(9, 1));
    EXPECT_GT(five, 10);
    EXPECT_LT(five, kWellConditionedDesign);
    EXPECT_GT(one, 4 * five);
}

TEST(Fit, DesignConditioningIsInfiniteWithoutTiltsOrWithCoplanarTilts) {
    std::vector<Vec3> noTilt = test::sixFaces();
    noTilt.push_back(Vec3::UnitX());
    noTilt.push_back(Vec3::UnitY());
    noTilt.push_back(Vec3::UnitZ());
    EXPECT_TRUE(std::isinf(designConditioning(noTilt)));

    std::vector<Vec3> coplanar = test::sixFaces();
    coplanar.emplace_back(1, 1, 0);
    coplanar.emplace_back(-1, 2, 0);
    coplanar.emplace_back(3, -1, 0);
    EXPECT_TRUE(std::isinf(designConditioning(coplanar)));
}

TEST(Fit, DesignConditioningIsInfiniteWithFewerThanNineDirections) {
    auto directions = test::nominalDesign(9);
    directions.pop_back();
    EXPECT_TRUE(std::isinf(designConditioning(directions)));
}

TEST(Fit, DesignConditioningIgnoresDirectionLength) {
    auto directions = test::nominalDesign(9);
    const double unit = designConditioning(directions);
    for (Vec3& d : directions)
        d *= 9.79;
    EXPECT_NEAR(designConditioning(directions), unit, 1e-9 * unit);
}

TEST(Fit, DesignConditioningOfRandomPosesIsWorseThanThePapersDesign) {
    std::vector<double> values;
    for (uint64_t seed = 1; seed <= 50; ++seed)
        values.push_back(designConditioning(test::randomOrientations(9, seed)));
    EXPECT_GT(test::median(values), 5 * designConditioning(test::nominalDesign(9)));
}

} // namespace
} // namespace accel
