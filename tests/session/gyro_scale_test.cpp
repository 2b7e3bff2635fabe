// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyro's scale and misalignment from the live nine-pose run (issue 24,
 * item 4), through the session: the simulated MPU6050 turned through the
 * poses with a gyro that reads the turns through a gain G and a bias, the
 * fit of the moves (leave-one-move-out), its verdict in the report and the
 * Finished message, and what Save stores; and a run that never turns about
 * z, which says so and stores no scale.
 */
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "held_committer.h"
#include "session/calibration_session.h"
#include "session/gyro_scale.h"
#include "support/simulated_mpu6050.h"

namespace accel {
namespace {

constexpr double kGyroScale = 0.001064724; // rad/s per count, +-2000 deg/s

struct FinishedMessages : CalibrationSession::Listener {
    std::vector<std::pair<bool, std::string>> ends;
    void finished(bool ok, const std::string& message) override { ends.emplace_back(ok, message); }
};

class GyroScaleTest : public testing::Test {
protected:
    GyroScaleTest() : sensor_(test::SensorOptions{.seed = 41}), session_(committer_, {}) {
        session_.setListener(&events_);
        session_.setDevice(SessionDevice{"mpu6050", sensor_.options().scale,
                                         sensor_.options().rateHz, kGyroScale});
    }

    // The gyro's counts for the true body rate w (rad/s, sensor frame).
    std::array<int16_t, 3> gyroCounts(const Vec3& w) {
        std::normal_distribution<double> noise(0, 0.4); // counts, the emulator's
        const Vec3 v = (gain_ * w + bias_) / kGyroScale;
        return {int16_t(std::lround(v.x() + noise(rng_))),
                int16_t(std::lround(v.y() + noise(rng_))),
                int16_t(std::lround(v.z() + noise(rng_)))};
    }

    void feed(std::vector<Sample> samples, const Vec3& rate) {
        for (Sample& s : samples)
            s.gyroCounts = gyroCounts(rate);
        session_.feed(samples);
    }

    /*
     * The board turned from `from` to `to` the shortest way in 1.2 s, the
     * hand shaking it: the direction turns about n = from x to by the
     * angle, so the body turns at -n angle / T (dd/dt = -w x d); every
     * sample of the turn reads that rate, its rests none, which the
     * integral's trapezoids sum to exactly the angle.
     */
    void turn(const Vec3& from, const Vec3& to) {
        std::vector<Sample> samples = sensor_.transition(from, to, 1.2, 1.0);
        const Eigen::AngleAxisd turned(
            Eigen::Quaterniond::FromTwoVectors(from.normalized(), to.normalized()));
        const double seconds = double(samples.size()) / sensor_.options().rateHz;
        feed(std::move(samples), -turned.axis() * turned.angle() / seconds);
    }

    void rest(const Vec3& direction) { feed(sensor_.pose(direction, 3.5), Vec3::Zero()); }

    // Every pose of the design in order, each move through `via(from, to)`.
    template <typename Via>
    void playRun(Via via) {
        ASSERT_TRUE(session_.start("alice", request()));
        const std::vector<PoseSpec> design = poseDesign(9);
        rest(design[0].direction);
        for (size_t k = 1; k < design.size(); ++k) {
            Vec3 at = design[k - 1].direction;
            for (const Vec3& stop : via(at, design[k].direction)) {
                turn(at, stop);
                at = stop;
            }
            turn(at, design[k].direction);
            rest(design[k].direction);
        }
        ASSERT_EQ(session_.wizard().state(), WizardState::Review) << session_.wizard().lastError();
    }

    // The run played through `via`, then fitted: the report's "gyro", null
    // (and a failure) when the fit fails.
    template <typename Via>
    nlohmann::json fitRun(Via via) {
        playRun(via);
        Result<std::string> text = session_.fit("alice");
        if (!text) {
            ADD_FAILURE() << text.error().message;
            return nullptr;
        }
        return nlohmann::json::parse(*text).at("gyro");
    }

    StartRequest request() const {
        StartRequest r;
        r.secondsPerPose = 2;
        r.gravity.value = sensor_.options().gravity;
        return r;
    }

    // The T K that turns this gyro into the calibrated accelerometer's
    // frame: the accelerometer's S (V - O) = S K f = R f is the true frame
    // turned by R, and the gyro reads v = G w + b, so T K = R G^-1.
    Mat3 trueAxes() const {
        const Mat3 rotation = sensor_.truth().S * sensor_.sensitivity();
        return rotation * gain_.inverse();
    }

    test::SimulatedMpu6050 sensor_;
    test::HeldCommitter committer_;
    FinishedMessages events_;
    CalibrationSession session_;
    std::mt19937_64 rng_{24};
    // Within the datasheet (+-3 % scale, +-2 % cross-axis), as the emulator's.
    Mat3 gain_ =
        (Mat3() << 1.021, 0.008, -0.006, -0.009, 0.982, 0.007, 0.005, -0.004, 1.013).finished();
    Vec3 bias_{0.031, -0.052, 0.017}; // rad/s
};

// Stops that make the moves turn the board about every axis: the half
// turns about x and y (through +Y and +Z), the rest the shortest way.
std::vector<Vec3> aboutEveryAxis(const Vec3& from, const Vec3& to) {
    if (from.dot(to) < -0.9)
        return {from.z() != 0 ? Vec3::UnitY() : Vec3::UnitZ()};
    return {};
}

// Stops through +Z up: every turn then has z vertical at one end, so its
// axis (from x to) is level, never z.
std::vector<Vec3> neverAboutZ(const Vec3& from, const Vec3& to) {
    if (std::abs(from.z()) > 0.99 || std::abs(to.z()) > 0.99)
        return {};
    return {Vec3::UnitZ()};
}

TEST_F(GyroScaleTest, MovesAboutEveryAxisRecoverTheGyrosScaleAndMisalignment) {
    const nlohmann::json gyro = fitRun(aboutEveryAxis);
    ASSERT_FALSE(gyro.is_null());

    EXPECT_EQ(gyro["poses"], 9);
    EXPECT_EQ(gyro["rests"], 9);
    EXPECT_EQ(gyro["moves"], 8);
    EXPECT_EQ(gyro["moves_dropped"], 0);
    EXPECT_TRUE(gyro["determined"].get<bool>()) << gyro["undetermined"].dump();
    EXPECT_TRUE(gyro["scale_applies"].get<bool>()) << gyro["verdict"];
    EXPECT_TRUE(gyro["verdict"].get<std::string>().starts_with("applies: ")) << gyro["verdict"];
    ASSERT_TRUE(gyro.contains("held_out"));
    EXPECT_EQ(gyro["held_out"]["moves"], 8);
    EXPECT_EQ(gyro["held_out"]["folds"], 8); // leave-one-move-out
    const double heldOut = gyro["held_out"]["rms_error_deg"].get<double>();
    const double uncorrected = gyro["held_out"]["rms_error_uncorrected_deg"].get<double>();
    RecordProperty("held_out_deg", std::to_string(heldOut));
    RecordProperty("held_out_uncorrected_deg", std::to_string(uncorrected));
    // A 2 % gain turns 180 degrees 3.6 degrees wrong; fitted, what is left
    // is the noise of the rests' gravity (a tenth of a degree).
    EXPECT_GT(uncorrected, 1.0);
    EXPECT_LT(heldOut, 0.25 * uncorrected);
    for (int a = 0; a < 3; ++a)
        EXPECT_GT(gyro["rotation_deg"][a].get<double>(), 150) << a;

    // T K against the truth.
    Mat3 fitted;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            fitted(r, c) =
                gyro["misalignment"][r][c].get<double>() * gyro["scale"][c].get<double>();
    const Mat3 truth = trueAxes();
    const double worst = (fitted - truth).cwiseAbs().maxCoeff();
    RecordProperty("tk_worst_error", std::to_string(worst));
    EXPECT_LT(worst, 3e-3) << "fitted\n" << fitted << "\ntruth\n" << truth;

    // The Finished message says it too, and Save stores T and K.
    ASSERT_FALSE(events_.ends.empty());
    EXPECT_TRUE(events_.ends.back().first);
    EXPECT_NE(events_.ends.back().second.find("the gyro's scale and misalignment: applies"),
              std::string::npos)
        << events_.ends.back().second;
    ASSERT_TRUE(session_.save("alice", [](Result<void>) {}));
    ASSERT_EQ(committer_.records.size(), 1u);
    const std::optional<GyroCalibration>& stored = committer_.records[0].gyro;
    ASSERT_TRUE(stored);
    ASSERT_TRUE(stored->axes);
    EXPECT_EQ(stored->axes->scale.x(), gyro["scale"][0].get<double>());
    EXPECT_EQ(stored->axes->misalignment(1, 2), gyro["misalignment"][1][2].get<double>());
    EXPECT_EQ(stored->bias.y(), gyro["bias"][1].get<double>());
}

TEST_F(GyroScaleTest, MovesThatNeverTurnAboutZSaySoAndStoreNoScale) {
    const nlohmann::json gyro = fitRun(neverAboutZ);
    ASSERT_FALSE(gyro.is_null());
    EXPECT_EQ(gyro["moves"], 8);
    EXPECT_FALSE(gyro["determined"].get<bool>());
    EXPECT_FALSE(gyro["scale_applies"].get<bool>());
    // z turned by what the gain's cross-axis terms leak into it alone.
    EXPECT_LT(gyro["rotation_deg"][2].get<double>(), 0.05 * gyro["rotation_deg"][0].get<double>());
    bool namesZ = false;
    for (const auto& what : gyro["undetermined"])
        namesZ |= what.get<std::string>().starts_with("the scale of z");
    EXPECT_TRUE(namesZ) << gyro["undetermined"].dump();
    const std::string verdict = gyro["verdict"];
    EXPECT_TRUE(verdict.starts_with("not applied: the moves do not determine")) << verdict;
    EXPECT_NE(verdict.find("turn the board about its z axis between poses, with that axis level"),
              std::string::npos)
        << verdict;
    ASSERT_FALSE(events_.ends.empty());
    EXPECT_NE(events_.ends.back().second.find("the gyro's scale and misalignment: not applied"),
              std::string::npos)
        << events_.ends.back().second;

    ASSERT_TRUE(session_.save("alice", [](Result<void>) {}));
    ASSERT_EQ(committer_.records.size(), 1u);
    ASSERT_TRUE(committer_.records[0].gyro); // the bias still applies
    EXPECT_FALSE(committer_.records[0].gyro->axes);
}

TEST(GyroScaleVerdict, TooFewMovesToHoldOutOneIsNotApplied) {
    // Six moves: a fit, but none of six fits of five.
    fit::GyroFit fit;
    fit.converged = true;
    fit.determined = true;
    fit.moves = 6;
    const fit::GyroVerdict verdict = fit::judgeGyroFit(fit, std::nullopt, 7, "poses");
    EXPECT_FALSE(verdict.applies);
    EXPECT_EQ(verdict.text, "not applied: 6 moves are too few to test the fit on moves it did "
                            "not use (at least 7)");
    const fit::GyroVerdict worse =
        fit::judgeGyroFit(fit, fit::GyroHeldOut{0.9, 0.8, 8, 8}, 7, "poses");
    EXPECT_FALSE(worse.applies);
    EXPECT_TRUE(worse.text.starts_with("not applied: on moves it did not use")) << worse.text;
    const fit::GyroVerdict better =
        fit::judgeGyroFit(fit, fit::GyroHeldOut{0.1, 0.8, 8, 8}, 7, "poses");
    EXPECT_TRUE(better.applies);
}

} // namespace
} // namespace accel
