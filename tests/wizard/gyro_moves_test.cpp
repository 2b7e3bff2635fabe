// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyro's moves between the poses (wizard/gyro_moves.h): what is kept of
 * each, from one pose's still window to the next's, and when a move is
 * dropped (a hole in the samples, the gyro at its rails, longer than the
 * bound), on the recorder itself and through the wizard, whose rejected
 * captures between two poses are only more of the same move.
 */
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "support/simulated_mpu6050.h"
#include "wizard/calibration_wizard.h"
#include "wizard/gyro_moves.h"

namespace accel {
namespace {

constexpr int64_t kSecond = 1'000'000'000;
constexpr double kRateHz = 50;
constexpr int64_t kPeriodNs = kSecond / 50;

using Counts = std::array<int16_t, 3>;

// Feeds `recorder` samples at kRateHz from `fromNs` for `seconds`, the gyro
// reading `gyro`; returns the time of the next sample.
int64_t feedSamples(GyroMoveRecorder& recorder, int64_t fromNs, double seconds, const Counts& gyro,
                    int64_t periodNs = kPeriodNs) {
    const auto n = static_cast<int64_t>(std::llround(seconds * 1e9 / double(periodNs)));
    for (int64_t k = 0; k < n; ++k)
        recorder.add(fromNs + k * periodNs, fromNs + k * periodNs, gyro);
    return fromNs + n * periodNs;
}

// The board resting in a pose for 2 s from `fromNs` (the gyro reading
// `rest`), captured with that still window; returns the next sample's time.
int64_t restIn(GyroMoveRecorder& recorder, int64_t fromNs, unsigned pose, const std::string& label,
               const Vec3& accel, const Counts& rest, int64_t periodNs = kPeriodNs) {
    const int64_t end = feedSamples(recorder, fromNs, 2.0, rest, periodNs);
    recorder.poseCaptured(pose, label, accel, fromNs, end - periodNs);
    return end;
}

// The integral of a move's rates over its steps (the rectangle rule, as
// rotationPerAxisDegrees() sums them), counts x seconds.
Vec3 integral(const RecordedGyroMove& move) {
    Vec3 sum = Vec3::Zero();
    for (size_t j = 0; j < move.rates.size(); ++j)
        sum += move.rates[j] * move.dt[j];
    return sum;
}

TEST(GyroMoves, AMoveRunsFromOnePosesStillWindowToTheNextsInTimeOrder) {
    GyroMoveRecorder recorder;
    recorder.start(kRateHz);
    const Counts rest{0, 0, 0};
    // Pose 3 first (captured out of order), still from 0 to 2 s.
    int64_t t = restIn(recorder, 0, 3, "+X up", Vec3(1, 0, 0), rest);
    EXPECT_TRUE(recorder.moves().empty());
    // A turn of 1 s at 100 counts about y, then pose 1 still for 2 s.
    t = feedSamples(recorder, t, 1.0, Counts{0, 100, 0});
    t = restIn(recorder, t, 1, "+Z up", Vec3(0, 0, 1), rest);

    ASSERT_EQ(recorder.moves().size(), 1u);
    const RecordedGyroMove& move = recorder.moves().front();
    EXPECT_EQ(move.fromPose, 3u);
    EXPECT_EQ(move.toPose, 1u);
    EXPECT_EQ(move.accelBefore, Vec3(1, 0, 0));
    EXPECT_EQ(move.accelAfter, Vec3(0, 0, 1));
    // Half a second into each still window (the detector's window), the
    // whole turn between: from 1.48 s (pose 3's last sample, 1.98 s, less
    // the edge) to 3.5 s (pose 1's first, 3 s, and the edge), both included.
    EXPECT_EQ(move.rates.size(), 102u);
    EXPECT_NEAR(move.dt.front(), 0.02, 1e-12);
    const Vec3 turned = integral(move);
    EXPECT_NEAR(turned.y(), 100.0, 1e-9);
    EXPECT_NEAR(turned.x(), 0, 1e-12);
    EXPECT_TRUE(recorder.dropped().empty());
}

TEST(GyroMoves, AHoleInTheMoveDropsItAndSaysWhy) {
    GyroMoveRecorder recorder;
    recorder.start(kRateHz);
    const Counts rest{3, -2, 1};
    int64_t t = restIn(recorder, 0, 1, "+Z up", Vec3(0, 0, 1), rest);
    t = feedSamples(recorder, t, 0.5, Counts{80, 0, 0});
    t += 3 * kPeriodNs; // three samples lost (a FIFO overflow)
    t = feedSamples(recorder, t, 0.5, Counts{80, 0, 0});
    t = restIn(recorder, t, 2, "-Z up", Vec3(0, 0, -1), rest);
    EXPECT_TRUE(recorder.moves().empty());
    ASSERT_EQ(recorder.dropped().size(), 1u);
    EXPECT_EQ(recorder.dropped()[0].fromPose, 1u);
    EXPECT_EQ(recorder.dropped()[0].toPose, 2u);
    EXPECT_NE(recorder.dropped()[0].reason.find("the move from pose 1 (+Z up) to pose 2 (-Z up) "
                                                "is not used"),
              std::string::npos)
        << recorder.dropped()[0].reason;
    EXPECT_NE(recorder.dropped()[0].reason.find("hole"), std::string::npos);

    // The next move, without a hole, is kept: a hole is judged per move.
    t = feedSamples(recorder, t, 1.0, Counts{0, 0, 90});
    t = restIn(recorder, t, 5, "+Y up", Vec3(0, 1, 0), rest);
    ASSERT_EQ(recorder.moves().size(), 1u);
    EXPECT_EQ(recorder.moves()[0].fromPose, 2u);
}

TEST(GyroMoves, AHoleWithinTheNextPosesStillWindowLeavesTheMoveWhole) {
    GyroMoveRecorder recorder;
    recorder.start(kRateHz);
    const Counts rest{0, 0, 0};
    int64_t t = restIn(recorder, 0, 1, "+Z up", Vec3(0, 0, 1), rest);
    t = feedSamples(recorder, t, 1.0, Counts{50, 0, 0});
    const int64_t restNs = t;
    t = feedSamples(recorder, t, 1.0, rest); // past the edge of the window
    t += 5 * kPeriodNs;
    t = feedSamples(recorder, t, 1.0, rest);
    recorder.poseCaptured(2, "-Z up", Vec3(0, 0, -1), restNs, t - kPeriodNs);
    ASSERT_EQ(recorder.moves().size(), 1u);
    EXPECT_NEAR(integral(recorder.moves()[0]).x(), 50.0, 1e-9);
}

TEST(GyroMoves, ASampleWithoutTheGyroOrAtItsRailDropsTheMove) {
    for (bool rail : {false, true}) {
        GyroMoveRecorder recorder;
        recorder.start(kRateHz);
        const Counts rest{0, 0, 0};
        int64_t t = restIn(recorder, 0, 1, "+Z up", Vec3(0, 0, 1), rest);
        t = feedSamples(recorder, t, 0.5, Counts{500, 0, 0});
        if (rail)
            recorder.add(t, t, Counts{32767, 0, 0});
        else
            recorder.add(t, t, std::nullopt);
        t = feedSamples(recorder, t + kPeriodNs, 0.5, Counts{500, 0, 0});
        t = restIn(recorder, t, 2, "-Z up", Vec3(0, 0, -1), rest);
        EXPECT_TRUE(recorder.moves().empty());
        ASSERT_EQ(recorder.dropped().size(), 1u);
        EXPECT_NE(recorder.dropped()[0].reason.find(rail ? "end of its range" : "hole"),
                  std::string::npos)
            << recorder.dropped()[0].reason;
    }
}

TEST(GyroMoves, AMoveLongerThanTheBoundIsDroppedAndWhatIsKeptStaysBounded) {
    GyroMoveRecorder recorder;
    recorder.start(kRateHz, GyroMoveLimits{.maxSeconds = 10});
    const Counts rest{0, 0, 0};
    int64_t t = restIn(recorder, 0, 1, "+Z up", Vec3(0, 0, 1), rest);
    t = feedSamples(recorder, t, 9.0, Counts{10, 0, 0});
    // Within the bound, the whole move is held.
    EXPECT_GE(recorder.pending(), size_t(9.5 * kRateHz));
    size_t most = 0;
    for (int k = 0; k < 60; ++k) { // a minute more of it
        t = feedSamples(recorder, t, 1.0, Counts{10, 0, 0});
        most = std::max(most, recorder.pending());
    }
    // Past it, only the newest seconds (for the next move's start).
    EXPECT_LE(most, size_t(10.5 * kRateHz));
    EXPECT_LE(recorder.pending(), size_t(3 * kRateHz) + 1);
    t = restIn(recorder, t, 2, "-Z up", Vec3(0, 0, -1), rest);
    EXPECT_TRUE(recorder.moves().empty());
    ASSERT_EQ(recorder.dropped().size(), 1u);
    EXPECT_NE(recorder.dropped()[0].reason.find("more than 10 s"), std::string::npos)
        << recorder.dropped()[0].reason;
}

TEST(GyroMoves, NoMoveOpenKeepsOnlyTheLastSeconds) {
    GyroMoveRecorder recorder;
    recorder.start(kRateHz);
    feedSamples(recorder, 0, 600.0, Counts{1, 2, 3}); // ten minutes before a first pose
    EXPECT_LE(recorder.pending(), size_t(3 * kRateHz) + 1);
}

TEST(GyroMoves, AtAFastRateSamplesAreAveragedToAtMost200ASecondWithTheSameIntegral) {
    GyroMoveRecorder recorder;
    recorder.start(1000);
    const int64_t period = kSecond / 1000;
    const Counts rest{0, 0, 0};
    int64_t t = restIn(recorder, 0, 1, "+Z up", Vec3(0, 0, 1), rest, period);
    t = feedSamples(recorder, t, 1.0, Counts{-40, 25, 7}, period);
    t = restIn(recorder, t, 2, "-Z up", Vec3(0, 0, -1), rest, period);
    ASSERT_EQ(recorder.moves().size(), 1u);
    const RecordedGyroMove& move = recorder.moves()[0];
    // 2 s of samples (0.5 + 1 + 0.5), five to an entry.
    EXPECT_NEAR(double(move.rates.size()), 400, 2);
    EXPECT_NEAR(move.dt[1], 0.005, 1e-12);
    const Vec3 turned = integral(move);
    EXPECT_NEAR(turned.x(), -40, 1e-6);
    EXPECT_NEAR(turned.y(), 25, 1e-6);
    EXPECT_NEAR(turned.z(), 7, 1e-6);
}

/*
 * Through the wizard: a person places pose 1, turns the board (the gyro
 * reads the turn), rests it somewhere that is not pose 2 (rejected, the
 * gyro at its bias), turns again and places pose 2: one move, from pose 1's
 * window to pose 2's, holding both turns; a cancel forgets everything.
 */
class WizardGyroMovesTest : public testing::Test {
protected:
    WizardGyroMovesTest() : sensor_(test::SensorOptions{.seed = 24}) {}

    WizardOptions options() const {
        WizardOptions o;
        o.poses = 9;
        o.secondsPerPose = 2;
        o.gravity.value = sensor_.options().gravity;
        o.scale = sensor_.options().scale;
        o.rateHz = sensor_.options().rateHz;
        o.device = "mpu6050";
        return o;
    }

    // Samples with the gyro reading `rate` counts on top of the bias.
    void feed(std::vector<Sample> samples, const Vec3& rate) {
        for (Sample& s : samples) {
            const Vec3 g = kBias + rate;
            s.gyroCounts = Counts{int16_t(std::lround(g.x())), int16_t(std::lround(g.y())),
                                  int16_t(std::lround(g.z()))};
        }
        wizard_.feed(samples);
    }
    void still(const Vec3& dir, double seconds) { feed(sensor_.pose(dir, seconds), Vec3::Zero()); }
    void turn(const Vec3& from, const Vec3& to, const Vec3& rate) {
        feed(sensor_.transition(from, to, 1.0), rate);
    }

    Vec3 direction(unsigned pose) const { return poseDesign(9)[pose - 1].direction; }

    static inline const Vec3 kBias{12, -7, 3};
    test::SimulatedMpu6050 sensor_;
    CalibrationWizard wizard_;
};

TEST_F(WizardGyroMovesTest, ARejectedCaptureBetweenTwoPosesIsPartOfTheOneMove) {
    ASSERT_TRUE(wizard_.start(options()));
    still(direction(1), 4);
    ASSERT_TRUE(wizard_.isCaptured(1));
    const Vec3 wrong = Vec3(1, 0, 1).normalized(); // a tilt, not pose 2 (-Z up)
    turn(direction(1), wrong, Vec3(0, 60, 0));
    still(wrong, 4); // rejected: not the pose asked for
    EXPECT_FALSE(wizard_.lastError().empty());
    EXPECT_FALSE(wizard_.isCaptured(2));
    turn(wrong, direction(2), Vec3(0, 90, 0));
    still(direction(2), 4);
    ASSERT_TRUE(wizard_.isCaptured(2));

    const GyroMoveRecorder& moves = wizard_.gyroMoves();
    ASSERT_EQ(moves.moves().size(), 1u);
    EXPECT_TRUE(moves.dropped().empty());
    const RecordedGyroMove& move = moves.moves()[0];
    EXPECT_EQ(move.fromPose, 1u);
    EXPECT_EQ(move.toPose, 2u);
    EXPECT_EQ(move.fromLabel, "+Z up");
    // Both turns (50 samples of 60 and of 90 counts at 50 Hz), the bias
    // over the whole of it: nothing lost to the rejected rest.
    const Vec3 turned = integral(move);
    double seconds = 0;
    for (double dt : move.dt)
        seconds += dt;
    const Vec3 rotation = turned - kBias * seconds;
    EXPECT_NEAR(rotation.y(), 150, 1e-6);
    EXPECT_NEAR(rotation.x(), 0, 1e-6);
    // From pose 1's still window (at least its last half second) to pose
    // 2's, so at least the 6 s between them.
    EXPECT_GT(seconds, 6.0);
    // The accelerometer's means of the two poses, as captured.
    EXPECT_LT(angleBetweenDeg(move.accelBefore, direction(1)), 5);
    EXPECT_LT(angleBetweenDeg(move.accelAfter, direction(2)), 5);

    wizard_.cancel();
    EXPECT_TRUE(wizard_.gyroMoves().moves().empty());
    EXPECT_EQ(wizard_.gyroMoves().pending(), 0u);
}

TEST_F(WizardGyroMovesTest, ACaptureGivenUpForMotionIsPartOfTheMoveToo) {
    WizardOptions o = options();
    o.autoCapture = false;
    ASSERT_TRUE(wizard_.start(o));
    still(direction(1), 3);
    ASSERT_TRUE(wizard_.capture(1));
    still(direction(1), 3);
    ASSERT_TRUE(wizard_.isCaptured(1));
    turn(direction(1), direction(2), Vec3(80, 0, 0));
    // Capture(2) asked for, the board still for a while, then moved again
    // (a turn about z, which leaves -Z up): the capture is given up.
    ASSERT_TRUE(wizard_.capture(2));
    still(direction(2), 1.5);
    feed(sensor_.transition(direction(2), direction(2), 1.0, 3.0), Vec3(0, 0, 70));
    EXPECT_NE(wizard_.lastError().find("moved during the capture"), std::string::npos)
        << wizard_.lastError();
    ASSERT_TRUE(wizard_.capture(2));
    still(direction(2), 3);
    ASSERT_TRUE(wizard_.isCaptured(2));

    ASSERT_EQ(wizard_.gyroMoves().moves().size(), 1u);
    const RecordedGyroMove& move = wizard_.gyroMoves().moves()[0];
    double seconds = 0;
    for (double dt : move.dt)
        seconds += dt;
    const Vec3 rotation = integral(move) - kBias * seconds;
    EXPECT_NEAR(rotation.x(), 80, 1e-6); // the turn to pose 2
    EXPECT_NEAR(rotation.z(), 70, 1e-6); // and the turn during the capture given up
}

TEST_F(WizardGyroMovesTest, AClockStepBetweenTwoPosesDropsTheMoveTheWizardStillCaptures) {
    ASSERT_TRUE(wizard_.start(options()));
    still(direction(1), 4);
    std::vector<Sample> moving = sensor_.transition(direction(1), direction(2), 1.0);
    // The driver's clock steps by a minute mid-turn: the wizard's time line
    // counts one period (its capture goes on); the gyro's integral cannot.
    for (size_t i = moving.size() / 2; i < moving.size(); ++i)
        moving[i].timestampNs += 60 * kSecond;
    feed(moving, Vec3(0, 100, 0));
    std::vector<Sample> rest = sensor_.pose(direction(2), 4);
    for (Sample& s : rest)
        s.timestampNs += 60 * kSecond;
    feed(rest, Vec3::Zero());
    ASSERT_TRUE(wizard_.isCaptured(2));
    EXPECT_TRUE(wizard_.gyroMoves().moves().empty());
    ASSERT_EQ(wizard_.gyroMoves().dropped().size(), 1u);
    EXPECT_NE(wizard_.gyroMoves().dropped()[0].reason.find("hole"), std::string::npos);
}

} // namespace
} // namespace accel
