// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The wizard can never be stuck: seeded random sequences of what a person
 * does with the board (moves, taps, holds, wrong poses, holds in the right
 * pose cut short), each followed by the board coming to rest in an
 * acceptable pose.  Whatever came before, that rest is captured within the
 * capture time plus one still-detector window.
 */
#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "capture/pose_design.h"
#include "capture/still_detector.h"
#include "support/simulated_mpu6050.h"
#include "wizard/calibration_wizard.h"

namespace accel {
namespace {

using test::SensorOptions;
using test::SimulatedMpu6050;

struct CaptureLog : CalibrationWizard::Listener {
    std::vector<unsigned> captured;
    size_t rejected = 0;
    std::string history; // the latest events, for a failure's message
    void poseCaptured(unsigned pose) override {
        captured.push_back(pose);
        note(fmt::format("captured {}", pose));
    }
    void poseRejected(unsigned pose, const std::string& reason) override {
        ++rejected;
        note(fmt::format("rejected {}: {}", pose, reason));
    }
    void stateChanged(WizardState state) override { note(wizardStateName(state)); }
    void note(const std::string& event) {
        history += event + "\n";
        if (history.size() > 4000)
            history.erase(0, history.size() - 4000);
    }
};

struct Mode {
    unsigned poses;
    double secondsPerPose;
    double rateHz;
};

void PrintTo(const Mode& mode, std::ostream* out) {
    *out << fmt::format("{} poses, {} s per pose, {} Hz", mode.poses, mode.secondsPerPose,
                        mode.rateHz);
}

// One person, one board, one seed.
class Person {
public:
    Person(uint64_t seed, const Mode& mode)
        : mode_(mode), rng_(seed),
          sensor_(SensorOptions{.seed = seed, .gravity = 9.8, .rateHz = mode.rateHz}),
          wizard_(&log_), design_(poseDesign(mode.poses)) {
        WizardOptions o;
        o.poses = mode.poses;
        o.secondsPerPose = mode.secondsPerPose;
        o.gravity.value = 9.8;
        o.scale = sensor_.options().scale;
        o.rateHz = mode.rateHz;
        EXPECT_TRUE(wizard_.start(o));
    }

    CalibrationWizard& wizard() { return wizard_; }
    const CaptureLog& log() const { return log_; }

    // A random direction the wizard will not accept for the pose it wants.
    Vec3 wrongDirection(unsigned wanted) {
        for (;;) {
            Vec3 d;
            if (coin(0.5)) {
                d = design_[pick(design_.size())].direction;
            } else {
                std::normal_distribution<double> n(0, 1);
                d = Vec3(n(rng_), n(rng_), n(rng_)).normalized();
            }
            // Well outside the tolerance, so that the sensor's own spread
            // (a few degrees) cannot make it acceptable.
            if (!poseMatchAngle(design_[wanted - 1], d, kPoseToleranceDeg + 8))
                return d;
        }
    }

    // Somewhere the wizard accepts for `pose`: up to 12 degrees off.
    Vec3 acceptableDirection(unsigned pose) {
        const Vec3 nominal = design_[pose - 1].direction;
        std::normal_distribution<double> n(0, 1);
        const Vec3 axis = nominal.cross(Vec3(n(rng_), n(rng_), n(rng_))).normalized();
        const double angle = uniform(0, 12) * M_PI / 180;
        return Eigen::AngleAxisd(angle, axis) * nominal;
    }

    // One random thing a person does.
    void act() {
        const unsigned wanted = std::max(1u, wizard_.pose());
        switch (pick(6)) {
        case 0: // pick the board up and put it down somewhere
            moveTo(coin(0.5) ? wrongDirection(wanted) : acceptableDirection(wanted));
            break;
        case 1: // a tap, or the board settling onto its edge
            tap();
            break;
        case 2: // hold it where it is
            hold(uniform(0.05, 2.5 * mode_.secondsPerPose));
            break;
        case 3: // the wrong pose, long enough to be told so
            moveTo(wrongDirection(wanted));
            hold(uniform(0.5, 3 * mode_.secondsPerPose));
            break;
        case 4: // the right pose, but not for long
            moveTo(acceptableDirection(wanted));
            hold(uniform(0.2, mode_.secondsPerPose));
            break;
        case 5: // a nudge: a few degrees, no shake
            moveTo(Eigen::AngleAxisd(uniform(1, 6) * M_PI / 180, perpendicular(at_)) * at_, 0.2);
            break;
        }
    }

    /*
     * The property: rests in an acceptable pose for the pose the wizard
     * wants, and returns the seconds from the first still sample to the
     * capture (a negative number when it is not captured within three
     * capture times).  nullopt when the move there completed the last
     * capture (the rest before it was long enough).
     */
    std::optional<double> restInAcceptablePose(unsigned& pose) {
        for (;;) {
            pose = std::max(1u, wizard_.pose());
            const size_t before = log_.captured.size();
            moveTo(acceptableDirection(pose));
            if (wizard_.state() == WizardState::Review)
                return std::nullopt;
            // The start of a move may still complete the previous rest's
            // capture: then aim for the next pose.
            if (log_.captured.size() == before)
                break;
        }
        const size_t before = log_.captured.size();
        const auto samples = sensor_.pose(at_, 3 * mode_.secondsPerPose);
        for (size_t i = 0; i < samples.size(); ++i) {
            wizard_.feed(std::span(samples).subspan(i, 1));
            if (log_.captured.size() > before) {
                EXPECT_EQ(log_.captured.back(), pose);
                return static_cast<double>(samples[i].timestampNs - samples[0].timestampNs) / 1e9;
            }
        }
        return -1.0;
    }

private:
    void moveTo(const Vec3& to, double shake = -1) {
        const double seconds = uniform(0.1, 1.5);
        wizard_.feed(sensor_.transition(at_, to, seconds, shake < 0 ? uniform(1, 6) : shake));
        at_ = to.normalized();
    }

    void tap() {
        auto samples = sensor_.pose(at_, uniform(0.2, 1.0));
        const size_t length = 1 + pick(5);
        const size_t start = pick(samples.size() - std::min(samples.size() - 1, length));
        const int axis = static_cast<int>(pick(3));
        const double kick = (coin(0.5) ? 1 : -1) * uniform(2000, 9000);
        for (size_t i = start; i < std::min(samples.size(), start + length); ++i)
            samples[i].counts[axis] =
                static_cast<int16_t>(std::clamp(samples[i].counts[axis] + kick, -32000.0, 32000.0));
        wizard_.feed(samples);
    }

    void hold(double seconds) { wizard_.feed(sensor_.pose(at_, seconds)); }

    static Vec3 perpendicular(const Vec3& v) {
        return v.cross(std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized();
    }

    double uniform(double a, double b) {
        return std::uniform_real_distribution<double>(a, b)(rng_);
    }
    size_t pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
    bool coin(double p) { return std::bernoulli_distribution(p)(rng_); }

    Mode mode_;
    std::mt19937_64 rng_;
    SimulatedMpu6050 sensor_;
    CaptureLog log_;
    CalibrationWizard wizard_;
    std::vector<PoseSpec> design_;
    Vec3 at_ = Vec3::UnitZ();
};

class WizardNoStallTest : public testing::TestWithParam<Mode> {};

TEST_P(WizardNoStallTest, AnAcceptableRestIsAlwaysCaptured) {
    const Mode mode = GetParam();
    // The capture time in whole detector windows (a window holds the
    // readings less than windowSeconds after its first), plus one window
    // for where the rest falls among them, plus the reading that closes a
    // window.
    const double window =
        std::ceil(StillOptions{}.windowSeconds * mode.rateHz - 1e-9) / mode.rateHz;
    const double bound =
        std::ceil(mode.secondsPerPose / window - 1e-9) * window + window + 1.5 / mode.rateHz;
    constexpr uint64_t kSequences = 400;
    double worst = 0;
    size_t rests = 0, rejections = 0;
    for (uint64_t seed = 1; seed <= kSequences; ++seed) {
        Person person(seed * 7919 + mode.poses, mode);
        std::mt19937_64 lengths(seed);
        while (person.wizard().state() != WizardState::Review) {
            const size_t actions = std::uniform_int_distribution<size_t>(0, 8)(lengths);
            for (size_t i = 0; i < actions && person.wizard().state() != WizardState::Review; ++i)
                person.act();
            if (person.wizard().state() == WizardState::Review)
                break;
            unsigned pose = 0;
            const std::optional<double> rest = person.restInAcceptablePose(pose);
            if (!rest)
                break;
            const double took = *rest;
            ASSERT_GE(took, 0) << fmt::format("seed {}: pose {} never captured ({} poses, {} s)",
                                              seed, pose, mode.poses, mode.secondsPerPose)
                               << "\n"
                               << person.log().history;
            ASSERT_LE(took, bound)
                << fmt::format("seed {}: pose {} took {:.3f} s", seed, pose, took);
            worst = std::max(worst, took);
            ++rests;
        }
        rejections += person.log().rejected;
        EXPECT_TRUE(person.wizard().fit()) << "seed " << seed;
    }
    // The sequences do reach the states that used to stall.
    EXPECT_GT(rejections, kSequences);
    RecordProperty("rests", static_cast<int>(rests));
    RecordProperty("worst_ms", static_cast<int>(worst * 1000));
    fmt::print("{} rests after random sequences ({} rejections): worst {:.3f} s, bound {:.3f} s\n",
               rests, rejections, worst, bound);
}

INSTANTIATE_TEST_SUITE_P(Designs, WizardNoStallTest,
                         testing::Values(Mode{9, 3.0, 50}, Mode{12, 2.0, 100}, Mode{9, 5.0, 25}),
                         [](const testing::TestParamInfo<Mode>& param) {
                             return fmt::format("poses{}_{}s_{}hz", param.param.poses,
                                                param.param.secondsPerPose,
                                                static_cast<int>(param.param.rateHz));
                         });

} // namespace
} // namespace accel
