// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyro's bias from natural rests (issue 24, item 3): a board with a
 * gyro, its bias, white noise on both sensors, rests in orientations and
 * turns between them, simulated sample by sample.
 */
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "drift/gyro_bias_estimator.h"
#include "fit/thermal.h"

namespace accel {
namespace {

constexpr double kG = 9.80665;
constexpr double kRate = 100; // Hz
// The MPU6050's gyro noise, 0.005 deg/s/sqrt(Hz), over a 44 Hz bandwidth;
// the accelerometer's 400 ug/sqrt(Hz) over the same.
const double kGyroNoise = 0.005 * std::numbers::pi / 180 * std::sqrt(44.0);
const double kAccelNoise = 400e-6 * kG * std::sqrt(44.0);

using Vec = std::array<double, 3>;

Vec unitVector(Vec v) {
    const double n = std::hypot(v[0], v[1], v[2]);
    return {v[0] / n, v[1] / n, v[2] / n};
}

// A board the tests move: the accelerometer sees g along `facing`, the
// gyro its bias plus the rate the board turns at, both with noise.
class GyroBoard {
public:
    explicit GyroBoard(Vec bias, const GyroBiasOptions& options = {}, uint64_t seed = 1)
        : bias_(bias), estimator_(options), rng_(seed) {}

    // At rest in `direction` for `seconds`, turning at `spin` (rad/s) about
    // the direction of gravity: no accelerometer can see that.
    void rest(Vec direction, double seconds, Vec spin = {}) {
        facing_ = unitVector(direction);
        for (int i = 0; i < samples(seconds); ++i)
            feed(facing_, spin, kAccelNoise, kGyroNoise);
    }

    // Turned by hand to `direction` over `seconds`: the accelerometer sees
    // the direction sweep, the gyro the rate.
    void turn(Vec direction, double seconds) {
        const Vec to = unitVector(direction);
        const int n = samples(seconds);
        for (int i = 0; i < n; ++i) {
            const double t = double(i + 1) / n;
            Vec d;
            for (int a = 0; a < 3; ++a)
                d[a] = facing_[a] * (1 - t) + to[a] * t;
            feed(unitVector(d), {0.8, -0.5, 0.3}, kAccelNoise, kGyroNoise);
        }
        facing_ = to;
    }

    // Still on the accelerometer, the gyro shaken (a motor running nearby).
    void vibrate(double seconds, double gyroNoise) {
        for (int i = 0; i < samples(seconds); ++i)
            feed(facing_, {}, kAccelNoise, gyroNoise);
    }

    void gap(double seconds) { nowNs_ += static_cast<int64_t>(seconds * 1e9); }
    void setBias(Vec bias) { bias_ = bias; }
    void setTemperature(double celsius) { temperatureC_ = celsius; }
    // What the daemon subtracts before the estimator sees the reading.
    void setApplied(Vec applied) { applied_ = applied; }
    void feedWithoutGyro() {
        Reading r = reading(facing_, {}, kAccelNoise, kGyroNoise);
        r.gyro.reset();
        estimator_.add(r, applied_);
    }

    GyroBiasEstimator& estimator() { return estimator_; }
    const GyroBiasEstimate& estimate() const { return estimator_.estimate(); }

private:
    static int samples(double seconds) { return static_cast<int>(std::lround(seconds * kRate)); }

    Reading reading(Vec direction, Vec rate, double accelNoise, double gyroNoise) {
        std::normal_distribution<double> noise;
        Reading r;
        r.timestampNs = nowNs_;
        nowNs_ += static_cast<int64_t>(1e9 / kRate);
        r.temperatureC = temperatureC_;
        Vec gyro;
        for (int a = 0; a < 3; ++a) {
            r.corrected[a] = kG * direction[a] + accelNoise * noise(rng_);
            gyro[a] = bias_[a] + rate[a] + gyroNoise * noise(rng_) - applied_[a];
        }
        r.gyro = gyro;
        return r;
    }

    void feed(Vec direction, Vec spin, double accelNoise, double gyroNoise) {
        estimator_.add(reading(direction, spin, accelNoise, gyroNoise), applied_);
    }

    Vec bias_, applied_{}, facing_{0, 0, 1};
    double temperatureC_ = 30;
    GyroBiasEstimator estimator_;
    std::mt19937_64 rng_;
    int64_t nowNs_ = 1'700'000'000'000'000'000;
};

// 1.7, -2.9 and 0.8 deg/s: within the datasheet's +-20.
const Vec kBias = {0.03, -0.05, 0.014};
const Vec kFaces[] = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {0, 0, -1}, {-1, 0, 0}, {0, 1, 0}};

// A rest of a few seconds averages ~300 samples of 0.0006 rad/s noise.
constexpr double kTolerance = 1e-4; // rad/s (0.006 deg/s)

void expectBias(const GyroBiasEstimate& estimate, Vec truth, double tolerance = kTolerance) {
    for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(estimate.bias[a], truth[a], tolerance) << "axis " << a;
}

void restsInFaces(GyroBoard& board, int rests, double seconds = 3.0) {
    for (int i = 0; i < rests; ++i) {
        board.turn(kFaces[i % 6], 1.0);
        board.rest(kFaces[i % 6], seconds);
    }
}

TEST(GyroBiasEstimator, NothingIsKnownBeforeARest) {
    GyroBoard board(kBias);
    board.rest({0, 0, 1}, 1.5); // shorter than a rest
    board.turn({1, 0, 0}, 1.0);
    const GyroBiasEstimate& estimate = board.estimate();
    EXPECT_FALSE(estimate.known());
    EXPECT_FALSE(estimate.settled);
    EXPECT_EQ(estimate.restsSeen, 0u);
    EXPECT_TRUE(std::isnan(estimate.bias[0]));
}

TEST(GyroBiasEstimator, ThreeRestsSettleOnTheTrueBias) {
    GyroBoard board(kBias);
    restsInFaces(board, 2);
    board.turn({0, 1, 0}, 1.0); // the second rest ends with the move
    EXPECT_EQ(board.estimate().rests, 2u);
    EXPECT_FALSE(board.estimate().settled); // two are not enough evidence
    expectBias(board.estimate(), kBias);

    board.rest({0, 1, 0}, 3.0);
    board.turn({1, 0, 0}, 1.0);
    const GyroBiasEstimate& estimate = board.estimate();
    EXPECT_EQ(estimate.rests, 3u);
    EXPECT_TRUE(estimate.settled);
    expectBias(estimate, kBias);
    EXPECT_NEAR(estimate.temperatureC, 30, 1e-9);
}

TEST(GyroBiasEstimator, TheRestsAreOfTheRawGyroWhateverIsSubtracted) {
    // The daemon subtracts the calibration's bias, then the estimate: the
    // estimate is of the chip's own zero-rate output either way.
    GyroBoard board(kBias);
    board.setApplied({0.02, -0.04, 0.0});
    restsInFaces(board, 2);
    board.setApplied({0.031, -0.049, 0.013});
    restsInFaces(board, 2);
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().rests, 4u);
    expectBias(board.estimate(), kBias);
}

TEST(GyroBiasEstimator, ASpinNoAccelerometerSeesDoesNotPolluteTheEstimate) {
    GyroBoard board(kBias);
    restsInFaces(board, 3);
    board.turn(kFaces[3], 1.0);
    board.rest(kFaces[3], 3.0); // a fourth rest, in progress
    const GyroBiasEstimate before = board.estimate();
    ASSERT_TRUE(before.settled);
    // The board turns about the vertical (a robot turning on the spot,
    // 3 deg/s): the accelerometer is still, the gyro's mean jumps.  The
    // rest in progress ends there; the spin itself is a steady "rest" the
    // gyro cannot tell from a bias, and the median outvotes it.
    board.rest(kFaces[3], 8.0, {0, 0, -0.05});
    board.rest(kFaces[3], 3.0);
    board.turn(kFaces[4], 1.0);
    const GyroBiasEstimate& after = board.estimate();
    EXPECT_EQ(after.kept, 6u); // the fourth rest, the spin, the rest after it
    EXPECT_EQ(after.rests, 5u);
    EXPECT_TRUE(after.settled);
    expectBias(after, kBias);
}

TEST(GyroBiasEstimator, AGyroThatIsNotQuietIsNoRest) {
    GyroBoard board(kBias);
    board.turn({1, 0, 0}, 1.0);
    board.vibrate(10.0, 0.05); // 3 deg/s of shaking on the gyro, the board level
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().restsSeen, 0u);
}

TEST(GyroBiasEstimator, AFastSpinIsNoBias) {
    GyroBoard board(kBias);
    board.turn({1, 0, 0}, 1.0);
    board.rest({1, 0, 0}, 5.0, {2.0, 0, 0}); // 115 deg/s about gravity
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().restsSeen, 0u);
    EXPECT_EQ(board.estimate().rejected, 1u);
}

TEST(GyroBiasEstimator, TheEstimateFollowsABiasThatMoved) {
    // The die warmed: the bias moved by 0.5 deg/s.  The new rests outnumber
    // the old among the last kRests, and the estimate is theirs.
    GyroBoard board(kBias);
    restsInFaces(board, 3);
    const Vec moved = {kBias[0] + 0.0087, kBias[1], kBias[2] - 0.004};
    board.setBias(moved);
    restsInFaces(board, 5);
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().rests, 5u);
    EXPECT_TRUE(board.estimate().settled);
    expectBias(board.estimate(), moved);
    // Bounded: the oldest rests leave the ring.
    restsInFaces(board, 10);
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().kept, GyroBiasEstimator::kRests);
    EXPECT_EQ(board.estimate().rests, GyroBiasEstimator::kRests);
}

TEST(GyroBiasEstimator, ALongRestIsCutAndAGapOrAMissingGyroEndsOne) {
    GyroBoard board(kBias);
    board.turn({0, 0, 1}, 1.0);
    board.rest({0, 0, 1}, 130.0); // two rests of 60 s, 10 s in progress
    EXPECT_EQ(board.estimate().restsSeen, 2u);
    board.gap(5.0); // the stream stopped: the 10 s are a rest of their own
    board.rest({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().restsSeen, 3u);
    board.rest({0, 0, 1}, 3.0);
    board.feedWithoutGyro(); // ends it like a gap
    EXPECT_EQ(board.estimate().restsSeen, 4u);
    board.rest({0, 0, 1}, 3.0);
    EXPECT_TRUE(board.estimator().flush()); // the stream stopped (idle, lost)
    EXPECT_EQ(board.estimate().restsSeen, 5u);
    expectBias(board.estimate(), kBias);
    board.estimator().reset();
    EXPECT_FALSE(board.estimate().known());
}

TEST(GyroBiasEstimator, TheEvidenceAndTheThresholdsAreSettings) {
    GyroBiasOptions options;
    options.minRests = 5;
    options.minRestSeconds = 4.0;
    GyroBoard board(kBias, options);
    restsInFaces(board, 4, 3.0); // too short now
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().restsSeen, 0u);
    restsInFaces(board, 4, 5.0);
    board.turn({0, 0, 1}, 1.0);
    EXPECT_EQ(board.estimate().rests, 4u);
    EXPECT_FALSE(board.estimate().settled);
    restsInFaces(board, 1, 5.0);
    board.turn({0, 0, 1}, 1.0);
    EXPECT_TRUE(board.estimate().settled);
}

// The gyro's b(T) (issue 24, item 3): 0.1, -0.06 and 0.15 deg/s per degC
// about 25 degC, a warm MPU6050's size (the datasheet allows +-20 deg/s over
// -40..85 degC), fitted over 20..60 degC.
ThermalDrift gyroModel() {
    const double degPerS = std::numbers::pi / 180;
    ThermalDrift drift;
    drift.referenceC = 25;
    drift.minC = 20;
    drift.maxC = 60;
    drift.coefficients = {{{0.1 * degPerS, 0}, {-0.06 * degPerS, 0}, {0.15 * degPerS, 0}}};
    return drift;
}

Vec biasAt(const ThermalDrift& model, double celsius) {
    const Vec3 d = model.offsetAt(celsius) - model.offsetAt(25);
    return {kBias[0] + d.x(), kBias[1] + d.y(), kBias[2] + d.z()};
}

// A die warming between rests: three rests at 30, 35 and 40 degC see biases
// 0.5 deg/s apart on x, which never agree within 0.2 deg/s as they are.
void warmingRests(GyroBoard& board, const ThermalDrift& model) {
    for (int i = 0; i < 3; ++i) {
        const double celsius = 30 + 5 * i;
        board.setTemperature(celsius);
        board.setBias(biasAt(model, celsius));
        board.turn(kFaces[i], 1.0);
        board.rest(kFaces[i], 3.0);
    }
    board.turn(kFaces[3], 1.0);
}

TEST(GyroBiasEstimator, WithoutAModelRestsAtDifferentTemperaturesDisagree) {
    const ThermalDrift model = gyroModel();
    GyroBoard board(kBias);
    warmingRests(board, model);
    EXPECT_EQ(board.estimate().kept, 3u);
    EXPECT_EQ(board.estimate().rests, 1u); // only the median's own
    EXPECT_FALSE(board.estimate().settled);
    // nullopt is no model: exactly as before.
    GyroBoard same(kBias);
    same.estimator().setThermal(std::nullopt, 25);
    warmingRests(same, model);
    EXPECT_EQ(same.estimate().bias, board.estimate().bias);
    EXPECT_EQ(same.estimate().rests, board.estimate().rests);
}

TEST(GyroBiasEstimator, RestsReferredThroughTheModelAgreeOnTheBiasAtTheReference) {
    const ThermalDrift model = gyroModel();
    GyroBoard board(kBias);
    board.estimator().setThermal(model, 25);
    warmingRests(board, model);
    EXPECT_EQ(board.estimate().rests, 3u);
    EXPECT_TRUE(board.estimate().settled);
    expectBias(board.estimate(), kBias);                  // the bias at 25 degC, not at the rests'
    EXPECT_NEAR(board.estimate().temperatureC, 35, 1e-9); // where the rests were

    // Referred to another temperature, the estimate is the bias there.
    EXPECT_TRUE(board.estimator().setThermal(model, 45));
    expectBias(board.estimate(), biasAt(model, 45));
    // NaN: the model's own reference, where d is zero (25 degC).
    board.estimator().setThermal(model, std::numeric_limits<double>::quiet_NaN());
    expectBias(board.estimate(), kBias);
}

TEST(GyroBiasEstimator, AModelGivenLaterRefersTheRestsAlreadyKept) {
    const ThermalDrift model = gyroModel();
    GyroBoard board(kBias);
    warmingRests(board, model);
    ASSERT_FALSE(board.estimate().settled);
    EXPECT_TRUE(board.estimator().setThermal(model, 25));
    EXPECT_TRUE(board.estimate().settled);
    expectBias(board.estimate(), kBias);
    // Removed again: back to the rests as they were.
    EXPECT_TRUE(board.estimator().setThermal(std::nullopt, 25));
    EXPECT_FALSE(board.estimate().settled);
    // A reset keeps the model (it is the calibration's, not the rests').
    board.estimator().setThermal(model, 25);
    board.estimator().reset();
    warmingRests(board, model);
    EXPECT_TRUE(board.estimate().settled);
}

TEST(GyroBiasEstimator, ARestWithoutATemperatureIsTakenAsItIs) {
    const ThermalDrift model = gyroModel();
    GyroBoard board(kBias);
    board.estimator().setThermal(model, 25);
    board.setTemperature(std::numeric_limits<double>::quiet_NaN());
    board.setBias(biasAt(model, 40)); // what it reads, warm, at an unknown temperature
    restsInFaces(board, 3);
    board.turn(kFaces[3], 1.0);
    EXPECT_TRUE(board.estimate().settled);
    expectBias(board.estimate(), biasAt(model, 40));
}

} // namespace
} // namespace accel
