// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "base/units.h"
#include "capture/still_detector.h"
#include "test_poses.h"

namespace accel {
namespace {

using test::SensorOptions;
using test::SimulatedMpu6050;

constexpr double kCountScale = 0.000598;

TEST(StillDetector, StillWindowDropsTheSettlingPart) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 4.0); // 200 samples at 50 Hz
    test::addSettling(samples, 50, 1);              // the first second moves
    const auto pose = test::rawPose("a", samples);
    const auto window = findStillWindow(pose.counts, 50, kCountScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_GE(window->begin, 50u);
    EXPECT_LE(window->begin, 75u);
    EXPECT_EQ(window->end, 200u);
}

TEST(StillDetector, StillWindowOfAStillPoseIsAllOfIt) {
    SimulatedMpu6050 sensor(SensorOptions{});
    const auto pose = test::rawPose("a", sensor.pose(Vec3(1, 1, 0), 3.0));
    const auto window = findStillWindow(pose.counts, 50, kCountScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_EQ(window->begin, 0u);
    EXPECT_EQ(window->end, 150u);
}

TEST(StillDetector, StillWindowRefusesAPoseThatIsNeverStill) {
    SimulatedMpu6050 sensor(SensorOptions{});
    auto samples = sensor.pose(Vec3(0, 0, 1), 3.0);
    test::addSettling(samples, samples.size() * 2, 2); // wobbles throughout
    const auto pose = test::rawPose("a", samples);
    EXPECT_FALSE(findStillWindow(pose.counts, 50, kCountScale, StillOptions{}));
}

TEST(StillDetector, StillWindowPicksWhereTheBoardCameToRestAfterSliding) {
    SimulatedMpu6050 sensor(SensorOptions{});
    // 1.5 s at rest, a slow slide over 1 s (no wobble, just a moving mean),
    // then 2.5 s at rest 10 degrees further on.
    auto samples = sensor.pose(Vec3(0, 0, 1), 1.5);
    for (int i = 0; i < 50; ++i) {
        const double angle = 10.0 * M_PI / 180 * i / 50;
        auto step = sensor.samples(Vec3(std::sin(angle), 0, std::cos(angle)) * kStandardGravity, 1);
        samples.push_back(step[0]);
    }
    const auto rest = sensor.samples(
        Vec3(std::sin(10.0 * M_PI / 180), 0, std::cos(10.0 * M_PI / 180)) * kStandardGravity, 125);
    samples.insert(samples.end(), rest.begin(), rest.end());
    const auto pose = test::rawPose("a", samples);
    const auto window = findStillWindow(pose.counts, 50, kCountScale, StillOptions{});
    ASSERT_TRUE(window);
    EXPECT_GE(window->begin, 100u);
    EXPECT_EQ(window->end, samples.size() - samples.size() % 25);
}

TEST(StillDetector, StillIntervalsOfARecording) {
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

// The one detector (issue 19): fed reading by reading, by timestamp.
TEST(StillDetector, StillDetectorFollowsRunsAndMotion) {
    StillDetector detector;
    using Verdict = StillDetector::Verdict;
    int64_t t = 0;
    const int64_t period = 20'000'000; // 50 Hz
    auto feed = [&](int count, std::array<double, 3> at, double wobble) {
        std::vector<Verdict> verdicts;
        for (int i = 0; i < count; ++i, t += period) {
            const double w = (i % 2 ? 1 : -1) * wobble;
            const auto v = detector.add(t, {at[0] + w, at[1], at[2] - w});
            if (v != Verdict::Pending)
                verdicts.push_back(v);
        }
        return verdicts;
    };
    // One second still: the first window closes when the 26th reading comes.
    auto v = feed(51, {0, 0, 9.8}, 0.01);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0], Verdict::Still);
    EXPECT_EQ(v[1], Verdict::Still);
    EXPECT_TRUE(detector.still());
    EXPECT_EQ(detector.runBegin(), 0u);
    EXPECT_EQ(detector.runEnd(), 50u);
    EXPECT_NEAR(detector.stillSeconds(), 1.0, 1e-9);
    // Shaking breaks the run.
    v = feed(25, {0, 0, 9.8}, 1.0);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0], Verdict::Moved);
    EXPECT_FALSE(detector.still());
    // Resting elsewhere starts a new run, which is motion for the old one.
    feed(50, {9.8, 0, 0}, 0.01);
    EXPECT_TRUE(detector.still());
    EXPECT_EQ(detector.runBegin(), 100u); // the first window without the shake
    // A slow slide beyond maxDrift (0.15 m/s^2) from the run's first window is motion.
    v = feed(26, {9.8, 0.3, 0}, 0.01);
    EXPECT_EQ(v.back(), Verdict::Moved);
    EXPECT_EQ(detector.runBegin(), 125u);
}

TEST(StillDetector, StillDetectorNeedsThreeReadingsAWindow) {
    // calib-wizard polls about 7 readings a second: 3-4 a window are enough,
    // 2 are not.
    StillDetector detector;
    for (int i = 0; i < 12; ++i)
        detector.add(i * 300'000'000LL, {0, 0, 9.8 + (i % 2) * 0.01});
    EXPECT_FALSE(detector.still());
    detector.reset();
    for (int i = 0; i < 12; ++i)
        detector.add(i * 150'000'000LL, {0, 0, 9.8 + (i % 2) * 0.01});
    EXPECT_TRUE(detector.still());
}

TEST(StillDetector, StillDetectorFinishJudgesAWholeLastWindowOnly) {
    StillDetector detector;
    for (int i = 0; i < 25; ++i)
        EXPECT_EQ(detector.add(i * 20'000'000LL, {0, 0, 9.8}), StillDetector::Verdict::Pending);
    EXPECT_EQ(detector.finish(), StillDetector::Verdict::Still);
    EXPECT_EQ(detector.runEnd(), 25u);
    StillDetector partial;
    for (int i = 0; i < 20; ++i)
        partial.add(i * 20'000'000LL, {0, 0, 9.8});
    EXPECT_EQ(partial.finish(), StillDetector::Verdict::Pending);
}

} // namespace
} // namespace accel
