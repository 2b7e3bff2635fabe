// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "capture/still_detector.h"
#include "test_poses.h"

namespace accel {
namespace {

using test::SensorOptions;
using test::SimulatedMpu6050;

constexpr double kScale = 0.000598;

TEST(Unit, StillWindowDropsTheSettlingPart) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 4.0); // 200 samples at 50 Hz
    test::addSettling(samples, 50, 1);              // the first second moves
    const auto pose = test::rawPose("a", samples);
    const auto window = findStillWindow(pose.counts, 50, kScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_GE(window->begin, 50u);
    EXPECT_LE(window->begin, 75u);
    EXPECT_EQ(window->end, 200u);
}

TEST(Unit, StillWindowOfAStillPoseIsAllOfIt) {
    SimulatedMpu6050 sensor(SensorOptions{});
    const auto pose = test::rawPose("a", sensor.pose(Vec3(1, 1, 0), 3.0));
    const auto window = findStillWindow(pose.counts, 50, kScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_EQ(window->begin, 0u);
    EXPECT_EQ(window->end, 150u);
}

TEST(Unit, StillWindowRefusesAPoseThatIsNeverStill) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 3.0);
    test::addSettling(samples, samples.size() * 2, 2); // wobbles throughout
    const auto pose = test::rawPose("a", samples);
    EXPECT_FALSE(findStillWindow(pose.counts, 50, kScale, StillOptions{}));
}

TEST(Unit, StillWindowPicksWhereTheBoardCameToRestAfterSliding) {
    SimulatedMpu6050 sensor(SensorOptions{});
    // 1.5 s at rest, a slow slide over 1 s (no wobble, just a moving mean),
    // then 2.5 s at rest 10 degrees further on.
    auto samples = sensor.pose(Vec3(0, 0, 1), 1.5);
    for (int i = 0; i < 50; ++i) {
        const double angle = 10.0 * M_PI / 180 * i / 50;
        auto step = sensor.samples(Vec3(std::sin(angle), 0, std::cos(angle)) * 9.80665, 1);
        samples.push_back(step[0]);
    }
    const auto rest = sensor.samples(
        Vec3(std::sin(10.0 * M_PI / 180), 0, std::cos(10.0 * M_PI / 180)) * 9.80665, 125);
    samples.insert(samples.end(), rest.begin(), rest.end());
    const auto pose = test::rawPose("a", samples);
    const auto window = findStillWindow(pose.counts, 50, kScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_GE(window->begin, 100u);
    EXPECT_EQ(window->end, samples.size() - samples.size() % 25);
}

TEST(Unit, StillIntervalsOfARecording) {
    SimulatedMpu6050 sensor(SensorOptions{});
    std::vector<Sample> all;
    uint64_t seed = 3;
    for (const Vec3& d : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, -1, 1)}) {
        auto still = sensor.pose(d, 4.0);
        test::addSettling(still, 40, seed++);
        all.insert(all.end(), still.begin(), still.end());
    }
    const auto recording = test::rawPose("r", all);
    IntervalOptions options;
    const auto intervals = findStillIntervals(recording.counts, 50, options);
    ASSERT_EQ(intervals.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_GE(intervals[i].begin, i * 200 + 40) << i;
        EXPECT_LE(intervals[i].end, (i + 1) * 200) << i;
        EXPECT_GE(intervals[i].size(), 100u) << i;
    }
    // With the initial static period as the reference, imu_tk's way.
    options.initStaticSeconds = 0.5;
    EXPECT_EQ(findStillIntervals(recording.counts, 50, options).size(), 3u);
}

} // namespace
} // namespace accel
