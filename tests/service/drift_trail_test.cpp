// SPDX-License-Identifier: LGPL-2.1-or-later
// The drift watch's estimate over time: a point per new value, bounded,
// thinned by half when full with its first and newest points kept.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "service/drift_trail.h"

namespace accel {
namespace {

TEST(DriftTrail, APointPerNewValueNoneWhileUnknown) {
    DriftTrail trail;
    trail.record(10, std::numeric_limits<double>::quiet_NaN());
    EXPECT_TRUE(trail.points().empty());
    trail.record(20, 0.4);
    trail.record(30, 0.4); // unchanged: the point of 20 still says it
    trail.record(40, 1.2);
    ASSERT_EQ(trail.points().size(), 2u);
    EXPECT_EQ(trail.points()[0], (DriftPoint{20, 0.4}));
    EXPECT_EQ(trail.points()[1], (DriftPoint{40, 1.2}));
    trail.clear();
    EXPECT_TRUE(trail.points().empty());
}

TEST(DriftTrail, BoundedAndStillCoveringTheWholeTime) {
    DriftTrail trail;
    const size_t total = 10 * DriftTrail::kMaxPoints;
    for (size_t i = 0; i < total; ++i)
        trail.record(1000 * (i + 1), double(i % 2 ? i : -double(i)));
    const auto& points = trail.points();
    ASSERT_LE(points.size(), DriftTrail::kMaxPoints);
    EXPECT_GE(points.size(), DriftTrail::kMaxPoints / 2);
    EXPECT_EQ(points.front().atUs, 1000u) << "the first point stays";
    EXPECT_EQ(points.back().atUs, 1000u * total) << "the newest is there";
    for (size_t i = 1; i < points.size(); ++i)
        EXPECT_LT(points[i - 1].atUs, points[i].atUs) << "oldest first";
}

} // namespace
} // namespace accel
