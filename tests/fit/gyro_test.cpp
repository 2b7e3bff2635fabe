// SPDX-License-Identifier: LGPL-2.1-or-later
// The gyroscope's scale and misalignment from the moves between rests, on a
// simulated hand-turned board: recovered when the moves turn it about every
// axis, scored on moves the fit did not use, and refused, by name, when they
// do not.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "fit/gyro_fit.h"

namespace accel::fit {
namespace {

constexpr double kGyroRateHz = 200;
constexpr double kRadians = std::numbers::pi / 180;

// A gyro as a datasheet allows: +-3 % scale, +-2 % cross-axis.
struct SimulatedGyro {
    GyroModel truth{(Mat3() << 1, 0.012, -0.018, -0.009, 1, 0.015, 0.02, -0.011, 1).finished(),
                    Vec3(1.02, 0.975, 1.01), Vec3(0.02, -0.035, 0.011)};
    double noiseRadPerS = 0.002; // ~0.005 deg/s/sqrt(Hz) at 200 Hz
    double accelNoise = 1e-3;    // a rest's mean direction, ~0.06 degrees

    // What the gyro reads for the true body rate w: v = (T K)^-1 w + b.
    Vec3 read(const Vec3& w, std::mt19937& rng) const {
        std::normal_distribution<double> noise(0, noiseRadPerS);
        const Mat3 tk = truth.misalignment * truth.scale.asDiagonal();
        return tk.inverse() * w + truth.bias + Vec3(noise(rng), noise(rng), noise(rng));
    }
};

// A move of `angleDegrees` about the body axis `axis` in 1.5 s, the rate a
// smooth bump (1 - cos), starting at body orientation `orientation`
// (body to world); gravity (world +z up, as an accelerometer at rest reads
// it) seen in the body frame before and after.
GyroMove turn(Mat3& orientation, const Vec3& axis, double angleDegrees, const SimulatedGyro& gyro,
              std::mt19937& rng) {
    const double duration = 1.5;
    const size_t n = size_t(duration * kGyroRateHz);
    const double angle = angleDegrees * kRadians;
    std::normal_distribution<double> noise(0, gyro.accelNoise);
    GyroMove move;
    move.gravityBefore =
        orientation.transpose() * Vec3::UnitZ() + Vec3(noise(rng), noise(rng), noise(rng));
    for (size_t j = 0; j <= n; ++j) {
        const double t = double(j) / kGyroRateHz;
        const double rate = angle / duration * (1 - std::cos(2 * std::numbers::pi * t / duration));
        move.rates.push_back(gyro.read(axis.normalized() * rate, rng));
        move.dt.push_back(1 / kGyroRateHz);
    }
    orientation = orientation * Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    move.gravityAfter =
        orientation.transpose() * Vec3::UnitZ() + Vec3(noise(rng), noise(rng), noise(rng));
    return move;
}

// Turns about x, y, z and between them, from a board that does not start
// level: every axis gets turned while it is not vertical.
std::vector<GyroMove> handTurnedRun(const SimulatedGyro& gyro, std::mt19937& rng) {
    Mat3 orientation = Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()).toRotationMatrix();
    const std::vector<std::pair<Vec3, double>> turns{
        {Vec3::UnitX(), 90},  {Vec3::UnitY(), 90},    {Vec3::UnitZ(), 90},  {Vec3::UnitX(), -120},
        {Vec3(1, 1, 0), 70},  {Vec3::UnitZ(), -100},  {Vec3::UnitY(), -80}, {Vec3(0, 1, 1), 110},
        {Vec3::UnitX(), 60},  {Vec3(1, 0, 1), -90},   {Vec3::UnitZ(), 120}, {Vec3::UnitY(), 100},
        {Vec3(1, -1, 1), 80}, {Vec3::UnitX(), -70},   {Vec3::UnitZ(), -80}, {Vec3::UnitY(), -60},
        {Vec3(-1, 1, 1), 90}, {Vec3(1, 1, -1), -100}, {Vec3::UnitX(), 130}, {Vec3::UnitZ(), 70},
    };
    std::vector<GyroMove> moves;
    for (const auto& [axis, angle] : turns)
        moves.push_back(turn(orientation, axis, angle, gyro, rng));
    return moves;
}

TEST(GyroFit, RecoversScaleAndMisalignmentFromAHandTurnedRun) {
    std::mt19937 rng(24);
    SimulatedGyro gyro;
    const std::vector<GyroMove> moves = handTurnedRun(gyro, rng);

    auto fit = fitGyro(moves, gyro.truth.bias);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_TRUE(fit->converged);
    EXPECT_TRUE(fit->determined) << (fit->undetermined.empty() ? "" : fit->undetermined.front());
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(fit->model.scale(a), gyro.truth.scale(a), 2e-3) << "axis " << a;
        EXPECT_LT(fit->scaleStderr(a), 2e-3);
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(fit->model.misalignment(r, c), gyro.truth.misalignment(r, c), 2e-3)
                << "T(" << r << "," << c << ")";
    EXPECT_LT(fit->rmsErrorDegrees, 0.2);
    EXPECT_GT(fit->rmsErrorUncorrectedDegrees, 1.0);
}

TEST(GyroFit, MovesNotFittedAreTurnedRightByTheFit) {
    std::mt19937 rng(2014);
    SimulatedGyro gyro;
    const std::vector<GyroMove> moves = handTurnedRun(gyro, rng);

    auto heldOut = gyroHeldOut(moves, gyro.truth.bias);
    ASSERT_TRUE(heldOut) << heldOut.error().message;
    EXPECT_EQ(heldOut->moves, moves.size());
    // Uncorrected, a 2 % scale error turns a 100-degree move 2 degrees wrong.
    EXPECT_GT(heldOut->rmsErrorUncorrectedDegrees, 1.0);
    EXPECT_LT(heldOut->rmsErrorDegrees, 0.25);
}

TEST(GyroFit, TurnsAboutTheVerticalOnlyDetermineNothing) {
    std::mt19937 rng(7);
    SimulatedGyro gyro;
    Mat3 orientation = Mat3::Identity(); // level: z is vertical throughout
    std::vector<GyroMove> moves;
    for (int k = 0; k < 10; ++k)
        moves.push_back(turn(orientation, Vec3::UnitZ(), k % 2 ? 90 : -120, gyro, rng));

    auto fit = fitGyro(moves, gyro.truth.bias);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_FALSE(fit->determined);
    ASSERT_FALSE(fit->undetermined.empty());
    bool namesZ = false;
    for (const std::string& what : fit->undetermined)
        namesZ |= what.starts_with("the scale of z");
    EXPECT_TRUE(namesZ);
}

TEST(GyroFit, TiltsInTwoPlanesLeaveTheThirdScaleUndetermined) {
    // Like the tomisuarez2 recording: tilts about x and y from level and back,
    // never a turn with z horizontal.  z's column of T K multiplies only the
    // little z rate that misalignment puts there, so it is barely seen, and
    // through it x's and y's terms are loose too: the fit says so rather
    // than return numbers that would make the board's gyro worse.
    std::mt19937 rng(11);
    SimulatedGyro gyro;
    Mat3 orientation = Mat3::Identity();
    std::vector<GyroMove> moves;
    for (int k = 0; k < 8; ++k) {
        const Vec3 axis = k % 2 ? Vec3::UnitX() : Vec3::UnitY();
        moves.push_back(turn(orientation, axis, 90, gyro, rng));
        moves.push_back(turn(orientation, axis, -90, gyro, rng));
    }
    auto fit = fitGyro(moves, gyro.truth.bias);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_FALSE(fit->determined);
    bool namesZ = false;
    for (const std::string& what : fit->undetermined)
        namesZ |= what.starts_with("the scale of z");
    EXPECT_TRUE(namesZ);
    EXPECT_LT(fit->rotationDegrees.z(), 0.05 * fit->rotationDegrees.x());
}

TEST(GyroFit, IntegrationTurnsGravityExactlyForAPerfectGyro) {
    std::mt19937 rng(1);
    SimulatedGyro gyro;
    gyro.truth = GyroModel{};
    gyro.noiseRadPerS = 0;
    gyro.accelNoise = 0;
    Mat3 orientation = Mat3::Identity();
    const GyroMove move = turn(orientation, Vec3(1, 2, 3), 135, gyro, rng);
    EXPECT_LT(moveErrorDegrees(GyroModel{}, move), 1e-3);
    EXPECT_NEAR(rotationPerAxisDegrees(std::span(&move, 1)).norm(), 135, 1e-6 + 135 * 0.3);
}

TEST(GyroFit, TooFewMovesOrBadReadingsAreErrors) {
    std::mt19937 rng(3);
    SimulatedGyro gyro;
    std::vector<GyroMove> moves = handTurnedRun(gyro, rng);
    std::vector<GyroMove> few(moves.begin(), moves.begin() + 3);
    auto tooFew = fitGyro(few, gyro.truth.bias);
    ASSERT_FALSE(tooFew);
    EXPECT_EQ(tooFew.error().kind, ErrorKind::Rejected);
    EXPECT_NE(tooFew.error().message.find("3 moves"), std::string::npos);

    moves[4].rates[10].y() = std::numeric_limits<double>::quiet_NaN();
    auto bad = fitGyro(moves, gyro.truth.bias);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().kind, ErrorKind::InvalidArgs);
    EXPECT_EQ(bad.error().message, "move 5: reading 11 is not a finite rate");

    moves[4].rates[10].y() = 0;
    moves[2].gravityAfter = Vec3::Zero();
    EXPECT_FALSE(fitGyro(moves, gyro.truth.bias));
}

} // namespace
} // namespace accel::fit
