// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The wizard driven by scripted samples from the simulated MPU6050: a person
 * turning the board through the poses, letting go (settling), sometimes
 * moving it, repeating a pose or placing the wrong one.
 */
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "support/held_out.h"
#include "support/simulated_mpu6050.h"
#include "wizard/calibration_wizard.h"

namespace accel {
namespace {

using test::SensorOptions;
using test::SimulatedMpu6050;

struct Events : CalibrationWizard::Listener {
    std::vector<WizardState> states;
    std::vector<unsigned> captured;
    std::vector<std::pair<unsigned, std::string>> rejected;
    std::vector<double> fractions;
    std::vector<std::pair<bool, std::string>> ends;

    void stateChanged(WizardState state) override { states.push_back(state); }
    void poseCaptured(unsigned pose) override { captured.push_back(pose); }
    void poseRejected(unsigned pose, const std::string& reason) override {
        rejected.emplace_back(pose, reason);
    }
    void progress(double fraction) override { fractions.push_back(fraction); }
    void finished(bool ok, const std::string& message) override { ends.emplace_back(ok, message); }
};

class WizardTest : public testing::Test {
protected:
    WizardTest() : sensor_(SensorOptions{.seed = 21}), wizard_(&events_) {}

    WizardOptions options(bool autoCapture) const {
        WizardOptions o;
        o.poses = 9;
        o.secondsPerPose = 3;
        o.gravity.value = sensor_.options().gravity;
        o.autoCapture = autoCapture;
        o.scale = sensor_.options().scale;
        o.device = "mpu6050";
        return o;
    }

    Vec3 direction(unsigned pose) const { return poseDesign(9)[pose - 1].direction; }

    // The board held still in a pose for `seconds`.
    void still(const Vec3& dir, double seconds) { wizard_.feed(sensor_.pose(dir, seconds)); }

    // The board being moved (wobbling hard) around a direction.
    void moving(const Vec3& dir, double seconds) {
        auto samples = sensor_.pose(dir, seconds);
        std::normal_distribution<double> wobble(0, 2500);
        for (Sample& s : samples)
            for (int a = 0; a < 3; ++a)
                s.counts[a] =
                    static_cast<int16_t>(std::clamp(s.counts[a] + wobble(rng_), -32000.0, 32000.0));
        wizard_.feed(samples);
    }

    // A person putting the board down in a pose: it moves, then rests.
    void place(const Vec3& dir, double seconds = 5) {
        moving(dir, 0.6);
        still(dir, seconds);
    }

    SimulatedMpu6050 sensor_;
    Events events_;
    CalibrationWizard wizard_;
    std::mt19937_64 rng_{5};
};

TEST_F(WizardTest, FullNinePoseRunWithAutoCapture) {
    ASSERT_TRUE(wizard_.start(options(true)));
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
    EXPECT_EQ(wizard_.poseCount(), 9u);
    for (unsigned pose = 1; pose <= 9; ++pose) {
        EXPECT_EQ(wizard_.pose(), pose);
        place(direction(pose));
    }
    EXPECT_EQ(events_.captured, (std::vector<unsigned>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
    EXPECT_TRUE(events_.rejected.empty());
    ASSERT_EQ(wizard_.state(), WizardState::Review);
    EXPECT_EQ(events_.fractions.back(), 1.0);

    const auto report = wizard_.fit();
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    const auto heldOut =
        test::heldOutError(report->fit.model, sensor_, test::randomOrientations(200, 3));
    EXPECT_LT(heldOut.rmsMg, 1.0);
    ASSERT_EQ(events_.ends.size(), 1u);
    EXPECT_TRUE(events_.ends[0].first);
    EXPECT_EQ(wizard_.state(), WizardState::Review);
    ASSERT_TRUE(wizard_.finish());
    EXPECT_EQ(wizard_.state(), WizardState::Idle);
    EXPECT_EQ(events_.states.front(), WizardState::Waiting);
    EXPECT_EQ(events_.states.back(), WizardState::Idle);
}

// A sensor that freezes part-way through a capture is rejected, also when
// the capture counted the stillness from before the freeze (found by
// reliability-faults once stillness carried over into Capture()).
TEST_F(WizardTest, ASensorFrozenPartWayThroughACaptureIsRejected) {
    ASSERT_TRUE(wizard_.start(options(false)));
    still(direction(1), 0.5);
    auto frozen = sensor_.pose(direction(1), 4);
    for (Sample& s : frozen)
        s.counts = frozen.front().counts;
    wizard_.feed(std::span(frozen).first(10));
    ASSERT_TRUE(wizard_.capture(1));
    wizard_.feed(std::span(frozen).subspan(10));
    EXPECT_TRUE(events_.captured.empty());
    ASSERT_FALSE(events_.rejected.empty());
    EXPECT_EQ(events_.rejected.back().first, 1u);
    EXPECT_NE(events_.rejected.back().second.find("stuck"), std::string::npos)
        << events_.rejected.back().second;
}

// Noise repeats a reading now and then; that is not a freeze.
TEST_F(WizardTest, ShortRunsOfEqualReadingsAreNotAFreeze) {
    ASSERT_TRUE(wizard_.start(options(false)));
    auto samples = sensor_.pose(direction(1), 5);
    for (size_t i = 20; i < samples.size(); i += 40)
        for (size_t k = 1; k < 6 && i + k < samples.size(); ++k)
            samples[i + k].counts = samples[i].counts;
    ASSERT_TRUE(wizard_.capture(1));
    wizard_.feed(samples);
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
    EXPECT_TRUE(events_.rejected.empty()) << events_.rejected.front().second;
}

TEST_F(WizardTest, ProgressRisesWhileCapturing) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    EXPECT_EQ(wizard_.state(), WizardState::Capturing);
    still(direction(1), 1.6);
    EXPECT_GT(wizard_.progress(), 0.3);
    EXPECT_LT(wizard_.progress(), 0.7);
    still(direction(1), 2.0);
    EXPECT_TRUE(std::is_sorted(events_.fractions.begin(), events_.fractions.end() - 1));
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
    EXPECT_EQ(wizard_.progress(), 0.0); // reset for the next pose
}

TEST_F(WizardTest, DetectedPosesInAnyOrder) {
    ASSERT_TRUE(wizard_.start(options(false)));
    for (unsigned pose : {7u, 1u, 9u, 2u, 5u, 3u, 8u, 4u, 6u}) {
        ASSERT_TRUE(wizard_.capture(0));
        place(direction(pose));
        ASSERT_EQ(events_.captured.back(), pose);
    }
    EXPECT_EQ(wizard_.state(), WizardState::Review);
    EXPECT_TRUE(wizard_.fit());
}

// Any order (PX4's "any of the orientations shown"): auto capture takes
// whichever pose still to do the board rests in; Pose is the next to do.
TEST_F(WizardTest, AnyOrderCapturesWhicheverPoseNotYetCapturedTheBoardRestsIn) {
    WizardOptions o = options(true);
    o.anyOrder = true;
    ASSERT_TRUE(wizard_.start(o));
    const std::vector<unsigned> order = {7, 3, 9, 1, 5, 2, 8, 4, 6};
    for (size_t i = 0; i < order.size(); ++i) {
        place(direction(order[i]));
        ASSERT_EQ(events_.captured.size(), i + 1) << "pose " << order[i];
        EXPECT_EQ(events_.captured.back(), order[i]);
        EXPECT_TRUE(wizard_.isCaptured(order[i]));
    }
    EXPECT_EQ(events_.captured, order);
    EXPECT_TRUE(events_.rejected.empty());
    ASSERT_EQ(wizard_.state(), WizardState::Review);
    const auto report = wizard_.fit();
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_LT(
        test::heldOutError(report->fit.model, sensor_, test::randomOrientations(200, 3)).rmsMg,
        1.0);
}

// A pose already done is never taken as a new one: said once per rest, with
// what is still to do, and the next rest in a pose to do is captured.
TEST_F(WizardTest, AnyOrderRefusesARepeatOfADonePoseAndSaysWhatIsLeft) {
    WizardOptions o = options(true);
    o.anyOrder = true;
    ASSERT_TRUE(wizard_.start(o));
    place(direction(5));
    place(direction(2));
    EXPECT_EQ(events_.captured, (std::vector<unsigned>{5, 2}));
    EXPECT_EQ(wizard_.pose(), 3u); // the suggestion: the next pose to do
    place(direction(5), 8);        // back to pose 5, a long rest
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 5u);
    EXPECT_EQ(events_.rejected[0].second,
              "this is pose 5 (+Y up) again, already captured; still to do: 1 (+Z up), 3 (+X up), "
              "4 (-X up), 6 (-Y up), 7 (+X+Y tilt), 8 (+Y+Z tilt), 9 (+Z+X tilt)");
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
    EXPECT_EQ(events_.captured.size(), 2u);
    // A pose in none of the design's: said with what is left.
    place(Vec3(1, 1, 1).normalized(), 8);
    ASSERT_EQ(events_.rejected.size(), 2u);
    EXPECT_NE(events_.rejected[1].second.find("none of the design's poses; still to do: 1 (+Z up)"),
              std::string::npos)
        << events_.rejected[1].second;
    place(direction(9));
    EXPECT_EQ(events_.captured, (std::vector<unsigned>{5, 2, 9}));
    // Capture(0) and an explicit Capture(n) still work in any order.
    EXPECT_FALSE(wizard_.capture(5));
}

// After nine poses, three more for an honest accuracy estimate: the
// session grows to the 12-pose design without losing what it has.
TEST_F(WizardTest, NinePosesGrowToTwelveForALeaveOneOutEstimate) {
    ASSERT_TRUE(wizard_.start(options(true)));
    EXPECT_FALSE(wizard_.extend(12)); // only in review
    for (unsigned pose = 1; pose <= 9; ++pose)
        place(direction(pose));
    ASSERT_EQ(wizard_.state(), WizardState::Review);
    ASSERT_TRUE(wizard_.fit());
    EXPECT_FALSE(wizard_.report()->fit.leaveOneOutRms); // nine: not estimated
    const auto refused = wizard_.extend(9);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().kind, ErrorKind::InvalidArgs);

    ASSERT_TRUE(wizard_.extend(12));
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
    EXPECT_EQ(wizard_.poseCount(), 12u);
    EXPECT_EQ(wizard_.capturedCount(), 9u);
    EXPECT_FALSE(wizard_.report());
    const auto twelve = poseDesign(12);
    for (unsigned pose = 1; pose <= 9; ++pose) {
        EXPECT_TRUE(wizard_.isCaptured(pose));
        EXPECT_EQ(wizard_.describePose(pose)->label, poseDesign(9)[pose - 1].label);
    }
    // The board still lies in pose 9: that rest is not taken as pose 10.
    still(direction(9), 4);
    EXPECT_EQ(wizard_.pose(), 10u);
    EXPECT_EQ(events_.captured.size(), 9u);
    for (unsigned pose = 10; pose <= 12; ++pose) {
        EXPECT_EQ(wizard_.pose(), pose);
        place(twelve[pose - 1].direction);
    }
    EXPECT_EQ(events_.captured.size(), 12u);
    ASSERT_EQ(wizard_.state(), WizardState::Review);
    const auto report = wizard_.fit();
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();
    EXPECT_EQ(report->poses.size(), 12u);
    ASSERT_TRUE(report->fit.leaveOneOutExpectedRms);
    EXPECT_LT(*report->fit.leaveOneOutExpectedRms / kMilliG, 2.0);
    EXPECT_EQ(wizard_.exportCapture().poses.size(), 12u);
}

TEST_F(WizardTest, MovedPoseIsRejectedAndRetried) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    still(direction(1), 1.6);
    moving(direction(1), 0.5);
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 1u);
    EXPECT_NE(events_.rejected[0].second.find("moved"), std::string::npos);
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
    EXPECT_EQ(wizard_.pose(), 1u);
    EXPECT_FALSE(wizard_.isCaptured(1));

    ASSERT_TRUE(wizard_.capture(1));
    place(direction(1));
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
}

TEST_F(WizardTest, SettlingIsNotMotion) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    moving(direction(1), 0.8); // the hand still on the board when Capture was pressed
    still(direction(1), 4);
    EXPECT_TRUE(events_.rejected.empty());
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
}

TEST_F(WizardTest, RepeatedPoseIsRejected) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    place(direction(1));
    ASSERT_EQ(events_.captured, std::vector<unsigned>{1});

    const auto again = wizard_.capture(1);
    ASSERT_FALSE(again);
    EXPECT_EQ(again.error().kind, ErrorKind::Rejected);

    ASSERT_TRUE(wizard_.capture(0)); // "detect", but the board was not turned
    still(direction(1), 4);
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_NE(events_.rejected[0].second.find("pose 1 (+Z up) is already captured"),
              std::string::npos)
        << events_.rejected[0].second;
    EXPECT_EQ(wizard_.capturedCount(), 1u);
}

TEST_F(WizardTest, WrongPoseIsRejectedWithWhatItLooksLike) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(3)); // +X up asked; the person puts it -X up
    place(direction(4));
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 3u);
    EXPECT_NE(events_.rejected[0].second.find("looks like pose 4 (-X up), not pose 3 (+X up)"),
              std::string::npos)
        << events_.rejected[0].second;
    EXPECT_FALSE(wizard_.isCaptured(3));
    EXPECT_FALSE(wizard_.isCaptured(4));
}

TEST_F(WizardTest, AutoCaptureWaitsForThePoseAskedFor) {
    ASSERT_TRUE(wizard_.start(options(true)));
    place(direction(4), 6); // resting, but not in pose 1: said once, not captured
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
    EXPECT_TRUE(events_.captured.empty());
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 1u);
    EXPECT_NE(events_.rejected[0].second.find("looks like pose 4 (-X up), not pose 1 (+Z up)"),
              std::string::npos)
        << events_.rejected[0].second;
    place(direction(1));
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
    EXPECT_EQ(wizard_.pose(), 2u);
    // Left where it was, the board neither captures nor complains.
    still(direction(1), 6);
    EXPECT_EQ(events_.captured.size(), 1u);
    EXPECT_EQ(events_.rejected.size(), 1u);
}

TEST_F(WizardTest, AutoCaptureSaysWhenAPoseIsRepeated) {
    ASSERT_TRUE(wizard_.start(options(true)));
    place(direction(1));
    place(direction(2));
    place(direction(1), 6); // back to pose 1 instead of pose 3
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 3u);
    EXPECT_NE(events_.rejected[0].second.find("this is pose 1 (+Z up) again, already captured"),
              std::string::npos)
        << events_.rejected[0].second;
    EXPECT_EQ(events_.captured, (std::vector<unsigned>{1, 2}));
}

// The stall: the board starts 14 degrees off pose 1 (accepted, so
// the capture starts), is moved into the exact pose 2 s into the rest
// (a rejection) and then held still.  It used to wait for a motion that had
// already happened; the rest is captured within the capture time.
TEST_F(WizardTest, RestAfterAMoveDuringTheCaptureIsCaptured) {
    ASSERT_TRUE(wizard_.start(options(true)));
    const double tilt = 14 * M_PI / 180;
    still(Vec3(std::sin(tilt), 0, std::cos(tilt)), 1.5);
    ASSERT_EQ(wizard_.state(), WizardState::Capturing);  // counting the rest so far
    still(Vec3(std::sin(tilt), 0, std::cos(tilt)), 0.8); // 2.3 s still, 2/3 captured
    wizard_.feed(sensor_.transition(Vec3(std::sin(tilt), 0, std::cos(tilt)), direction(1), 0.14,
                                    4.0)); // quick: inside one detector window
    still(direction(1), 3.6);
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_NE(events_.rejected[0].second.find("moved during the capture"), std::string::npos)
        << events_.rejected[0].second;
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
    EXPECT_EQ(wizard_.pose(), 2u);
}

// A tap shorter than one detector window, during the capture or after a
// rejection, leaves a rest that is captured like any other.
TEST_F(WizardTest, TapShorterThanAWindowDoesNotStall) {
    ASSERT_TRUE(wizard_.start(options(true)));
    place(direction(4), 4); // the wrong pose: said once
    ASSERT_EQ(events_.rejected.size(), 1u);
    place(direction(1), 2); // capturing pose 1 ...
    ASSERT_EQ(wizard_.state(), WizardState::Capturing);
    auto samples = sensor_.pose(direction(1), 0.1);
    for (Sample& s : samples)
        s.counts[0] = static_cast<int16_t>(s.counts[0] + 6000); // ... a tap
    wizard_.feed(samples);
    still(direction(1), 3.6);
    ASSERT_EQ(events_.rejected.size(), 2u);
    EXPECT_NE(events_.rejected[1].second.find("moved during the capture"), std::string::npos);
    EXPECT_EQ(events_.captured, std::vector<unsigned>{1});
}

TEST_F(WizardTest, AutoCaptureAcceptsAHandHeldTilt) {
    ASSERT_TRUE(wizard_.start(options(true)));
    for (unsigned pose = 1; pose <= 6; ++pose)
        place(direction(pose));
    // Pose 7 is the +X+Y tilt: held at 30 degrees instead of 45.
    place(Vec3(std::cos(30 * M_PI / 180), std::sin(30 * M_PI / 180), 0));
    EXPECT_EQ(events_.captured.back(), 7u);
}

TEST_F(WizardTest, SaturatedPoseIsRejected) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    auto samples = sensor_.pose(direction(1), 4);
    for (Sample& s : samples)
        s.counts[2] = INT16_MAX;
    wizard_.feed(samples);
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_NE(events_.rejected[0].second.find("axis z is saturated"), std::string::npos)
        << events_.rejected[0].second;
}

// The same rule for g as accelcald.conf and Start (fit/gravity.h).
TEST_F(WizardTest, StartRefusesGravityOutsideTheOneRange) {
    WizardOptions bad = options(true);
    bad.gravity.value = 9.5;
    const auto started = wizard_.start(bad);
    ASSERT_FALSE(started);
    EXPECT_NE(started.error().message.find("9.7-9.9 m/s^2"), std::string::npos)
        << started.error().message;
    bad.gravity = {};
    bad.gravity.latitudeDeg = 95;
    EXPECT_FALSE(wizard_.start(bad));
}

TEST_F(WizardTest, NeverStillTimesOut) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(2));
    moving(direction(2), 22);
    ASSERT_EQ(events_.rejected.size(), 1u);
    EXPECT_EQ(events_.rejected[0].first, 2u);
    EXPECT_NE(events_.rejected[0].second.find("never still"), std::string::npos);
    EXPECT_EQ(wizard_.state(), WizardState::Waiting);
}

TEST_F(WizardTest, CancelAbandonsTheRun) {
    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    place(direction(1));
    ASSERT_TRUE(wizard_.capture(2));
    still(direction(2), 1);
    wizard_.cancel();
    EXPECT_EQ(wizard_.state(), WizardState::Idle);
    ASSERT_EQ(events_.ends.size(), 1u);
    EXPECT_FALSE(events_.ends[0].first);
    EXPECT_EQ(events_.ends[0].second, "cancelled");
    EXPECT_TRUE(wizard_.exportCapture().poses.empty());
    EXPECT_EQ(wizard_.capture(1).error().kind, ErrorKind::InvalidState);
    EXPECT_FALSE(wizard_.fit());
    // And a new run can start.
    EXPECT_TRUE(wizard_.start(options(true)));
}

TEST_F(WizardTest, StartValidatesOptions) {
    WizardOptions o = options(true);
    o.poses = 10;
    EXPECT_EQ(wizard_.start(o).error().kind, ErrorKind::InvalidArgs);
    o = options(true);
    o.scale = 0;
    EXPECT_EQ(wizard_.start(o).error().kind, ErrorKind::InvalidArgs);
    o = options(true);
    o.gravity.value = 1.0;
    EXPECT_EQ(wizard_.start(o).error().kind, ErrorKind::InvalidArgs);
    o = options(true);
    o.secondsPerPose = 0;
    EXPECT_EQ(wizard_.start(o).error().kind, ErrorKind::InvalidArgs);
    EXPECT_EQ(wizard_.state(), WizardState::Idle);

    ASSERT_TRUE(wizard_.start(options(false)));
    ASSERT_TRUE(wizard_.capture(1));
    EXPECT_EQ(wizard_.start(options(false)).error().kind, ErrorKind::InvalidState);
    EXPECT_EQ(wizard_.capture(2).error().kind, ErrorKind::InvalidState);
    EXPECT_EQ(wizard_.capture(10).error().kind, ErrorKind::InvalidState);
}

TEST_F(WizardTest, FitBeforeAllPosesFails) {
    ASSERT_TRUE(wizard_.start(options(false)));
    const auto report = wizard_.fit();
    ASSERT_FALSE(report);
    EXPECT_NE(report.error().reason.find("0 of 9 poses captured"), std::string::npos);
    EXPECT_EQ(wizard_.capture(10).error().kind, ErrorKind::InvalidArgs);
}

TEST_F(WizardTest, ExportedCaptureRefitsToTheSameCalibration) {
    WizardOptions o = options(true);
    o.gravity = {};
    o.gravity.latitudeDeg = 45;
    o.gravity.altitudeM = 200;
    ASSERT_TRUE(wizard_.start(o));
    for (unsigned pose = 1; pose <= 9; ++pose)
        place(direction(pose));
    const auto report = wizard_.fit();
    ASSERT_TRUE(report) << failureToJson(report.error()).dump();

    const Capture capture = wizard_.exportCapture();
    EXPECT_EQ(capture.poses.size(), 9u);
    EXPECT_EQ(capture.poses[6].label, "+X+Y tilt");
    EXPECT_EQ(capture.device, "mpu6050");
    EXPECT_NEAR(capture.rateHz, 50, 0.01);
    ASSERT_TRUE(capture.gravity);
    EXPECT_NEAR(*capture.gravity, 9.8056, 1e-3);
    EXPECT_EQ(report->gravitySource, GravitySource::Capture);
    const auto parsed = parseCaptureJson(formatCaptureJson(capture));
    ASSERT_TRUE(parsed);
    const auto refit = calibrate(*parsed, CalibrateOptions{});
    ASSERT_TRUE(refit);
    EXPECT_LT((refit->fit.model.S - report->fit.model.S).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((refit->fit.model.O - report->fit.model.O).cwiseAbs().maxCoeff(), 1e-12);
}

// The driver may stamp samples with CLOCK_REALTIME, which can be set while
// a pose is captured: the capture neither completes early nor stalls.
TEST_F(WizardTest, ClockStepsNeitherShortenNorStallACapture) {
    for (const int64_t stepNs : {int64_t{3600} * 1'000'000'000, int64_t{-3600} * 1'000'000'000}) {
        ASSERT_TRUE(wizard_.start(options(false)));
        ASSERT_TRUE(wizard_.capture(1));
        auto samples = sensor_.pose(direction(1), 4.0); // 200 samples
        for (size_t i = 75; i < samples.size(); ++i)
            samples[i].timestampNs += stepNs;
        const std::span<const Sample> all(samples);
        wizard_.feed(all.first(120)); // 2.4 s of samples, across the step
        EXPECT_EQ(wizard_.state(), WizardState::Capturing) << stepNs;
        wizard_.feed(all.subspan(120));
        EXPECT_TRUE(wizard_.isCaptured(1)) << stepNs;
        EXPECT_TRUE(events_.rejected.empty()) << stepNs;
        wizard_.cancel();
    }
}

TEST_F(WizardTest, DescribePoseForTheBus) {
    EXPECT_FALSE(wizard_.describePose(1));
    ASSERT_TRUE(wizard_.start(options(true)));
    const auto pose = wizard_.describePose(7);
    ASSERT_TRUE(pose);
    EXPECT_EQ(pose->label, "+X+Y tilt");
    EXPECT_TRUE(pose->tilt);
    EXPECT_FALSE(wizard_.describePose(10));
    EXPECT_STREQ(wizardStateName(wizard_.state()), "waiting");
}

} // namespace
} // namespace accel
