// SPDX-License-Identifier: LGPL-2.1-or-later
#include "support/simulated_mpu6050.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "base/units.h"

namespace accel::test {

namespace {

constexpr double kMgPerG = 1000.0;

double uniform(std::mt19937_64& rng, double halfWidth) {
    return std::uniform_real_distribution<double>(-halfWidth, halfWidth)(rng);
}

Vec3 randomUnit(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    Vec3 v;
    do {
        // One draw per statement, z first: see randomOrientations().
        const double z = normal(rng);
        const double y = normal(rng);
        const double x = normal(rng);
        v = Vec3(x, y, z);
    } while (v.norm() < 1e-9);
    return v.normalized();
}

} // namespace

ThermalOptions ThermalOptions::warmup(double riseC, double tauS) {
    ThermalOptions thermal;
    thermal.warmupRiseC = riseC;
    thermal.warmupTauS = tauS;
    thermal.offsetDriftMgPerC = Vec3(0.5, 0.5, 0.9);
    thermal.sensitivityDriftPerC = 2e-4;
    return thermal;
}

SensorOptions SensorOptions::realistic(uint64_t seed) {
    SensorOptions options;
    options.seed = seed;
    options.nonlinearityFs = 0.005;
    options.placementErrorDeg = 1;
    options.offsetJumpMg = 1;
    return options;
}

/*
 * Noise RMS = density * sqrt(bandwidth): 1.83 mg at 400 ug/sqrt(Hz) and the
 * 21 Hz DLPF.  At 50 Hz consecutive samples are then nearly independent, so
 * white noise stands in for the filtered one.
 */
SimulatedMpu6050::SimulatedMpu6050(const SensorOptions& options)
    : options_(options), rng_(options.seed),
      noise_(0.0,
             options.noiseDensityUg * 1e-6 * kStandardGravity * std::sqrt(options.bandwidthHz)) {
    // Datasheet: sensitivity tolerance +-3 %, cross-axis +-2 %, board-level offset +-50 mg.
    sensitivity_ = Mat3::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            sensitivity_(i, j) += uniform(rng_, i == j ? 0.03 : 0.02);
    }
    for (int i = 0; i < 3; ++i)
        offset_[i] = uniform(rng_, 50.0 / kMgPerG * kStandardGravity);

    /*
     * The quadratic term k x^2 reaches nonlinearityFs of full scale at full
     * scale (k F^2 = nonlinearityFs F), with a random sign per axis.  Against
     * the best straight line over +-F that is half the figure, so 0.005 is a
     * part in the middle of the datasheet's +-0.5 % band.
     */
    const double fullScale = options_.fullScaleG * kStandardGravity;
    for (int i = 0; i < 3; ++i) {
        const double sign = uniform(rng_, 1.0) < 0 ? -1.0 : 1.0;
        quadratic_[i] = sign * options_.nonlinearityFs / fullScale;
    }
}

Vec3 SimulatedMpu6050::drawOffsetJump() {
    if (options_.offsetJumpMg == 0)
        return Vec3::Zero();
    return randomUnit(rng_) * options_.offsetJumpMg / kMgPerG * kStandardGravity;
}

Vec3 SimulatedMpu6050::placed(const Vec3& direction) {
    const Vec3 d = direction.normalized();
    if (options_.placementErrorDeg == 0)
        return d;
    // Tilt by exactly the placement error about a random axis perpendicular to d.
    const Vec3 axis = d.cross(randomUnit(rng_)).normalized();
    const double angle = options_.placementErrorDeg * std::numbers::pi / 180.0;
    return Eigen::AngleAxisd(angle, axis) * d;
}

Vec3 SimulatedMpu6050::expectedReading(const Vec3& specificForce, const Vec3& offsetJump,
                                       double temperatureC) const {
    const ThermalOptions& thermal = options_.thermal;
    const double gain =
        1 + thermal.sensitivityDriftPerC * (temperatureC - ThermalOptions::kReferenceC);
    const Vec3 linear = gain * (sensitivity_ * specificForce);
    return linear + quadratic_.cwiseProduct(linear.cwiseAbs2()) + offsetAt(temperatureC) +
           offsetJump;
}

double SimulatedMpu6050::temperatureAt(double seconds) const {
    const ThermalOptions& thermal = options_.thermal;
    double ambient = thermal.ambientC;
    const auto& curve = thermal.ambientCurve;
    if (!curve.empty()) {
        ambient = curve.back().second;
        if (seconds <= curve.front().first)
            ambient = curve.front().second;
        for (size_t i = 1; i < curve.size(); ++i) {
            const auto& [t0, c0] = curve[i - 1];
            const auto& [t1, c1] = curve[i];
            if (seconds > t0 && seconds <= t1) {
                ambient = c0 + (c1 - c0) * (seconds - t0) / (t1 - t0);
                break;
            }
        }
    }
    if (thermal.warmupRiseC == 0 || seconds <= 0)
        return ambient;
    return ambient + thermal.warmupRiseC * (1 - std::exp(-seconds / thermal.warmupTauS));
}

double SimulatedMpu6050::temperature() const {
    return temperatureAt(elapsedSeconds());
}

Vec3 SimulatedMpu6050::offsetAt(double temperatureC) const {
    const ThermalOptions& thermal = options_.thermal;
    const double d = temperatureC - ThermalOptions::kReferenceC;
    const Vec3 driftMg = thermal.offsetDriftMgPerC * d + thermal.offsetDriftMgPerC2 * (d * d);
    return offset_ + offsetDrift_ + driftMg / kMgPerG * kStandardGravity;
}

double SimulatedMpu6050::registerTemperature(double temperatureC) {
    // The driver's attributes: m degC = (raw + 12420) x 2.941176.
    constexpr double kOffset = 12420, kScaleMilli = 2.941176;
    const double raw = std::clamp(std::round(temperatureC * 1000 / kScaleMilli - kOffset),
                                  double(std::numeric_limits<int16_t>::min()),
                                  double(std::numeric_limits<int16_t>::max()));
    return (raw + kOffset) * kScaleMilli / 1000;
}

int16_t SimulatedMpu6050::quantise(double value) const {
    const double counts = std::round(value / options_.scale);
    // The ADC saturates at the int16 rails; so does the simulation.
    return static_cast<int16_t>(std::clamp(counts, double(std::numeric_limits<int16_t>::min()),
                                           double(std::numeric_limits<int16_t>::max())));
}

Sample SimulatedMpu6050::sample(const Vec3& specificForce) {
    const double temperatureC = temperature();
    const Vec3 mean = expectedReading(specificForce, currentJump_, temperatureC);
    Sample out;
    for (int i = 0; i < 3; ++i)
        out.counts[i] = quantise(mean[i] + noise_(rng_));
    out.timestampNs = timestampNs_;
    out.temperatureC = registerTemperature(temperatureC);
    timestampNs_ += std::llround(1e9 / options_.rateHz);
    return out;
}

std::vector<Sample> SimulatedMpu6050::samples(const Vec3& specificForce, size_t count) {
    std::vector<Sample> out;
    out.reserve(count);
    while (out.size() < count)
        out.push_back(sample(specificForce));
    return out;
}

std::vector<Sample> SimulatedMpu6050::transition(const Vec3& from, const Vec3& to, double seconds,
                                                 double shakeMs2) {
    const auto count = static_cast<size_t>(std::llround(seconds * options_.rateHz));
    const Eigen::Quaterniond turn =
        Eigen::Quaterniond::FromTwoVectors(from.normalized(), to.normalized());
    // Hand motion: a few random sinusoids between 0.5 and 3 Hz under a
    // sin(pi t / T) envelope, so the board starts and ends at rest.
    std::uniform_real_distribution<double> frequency(0.5, 3.0);
    std::uniform_real_distribution<double> phase(0.0, 2 * std::numbers::pi);
    std::array<Vec3, 3> amplitude;
    std::array<double, 3> hz{}, offset{};
    for (int k = 0; k < 3; ++k) {
        amplitude[k] = randomUnit(rng_) * shakeMs2;
        hz[k] = frequency(rng_);
        offset[k] = phase(rng_);
    }

    std::vector<Sample> out;
    out.reserve(count);
    for (size_t n = 0; n < count; ++n) {
        const double s = count > 1 ? double(n) / double(count - 1) : 1.0;
        const double t = double(n) / options_.rateHz;
        const Vec3 direction = Eigen::Quaterniond::Identity().slerp(s, turn) * from.normalized();
        Vec3 force = direction * options_.gravity;
        for (int k = 0; k < 3; ++k)
            force += amplitude[k] * std::sin(2 * std::numbers::pi * hz[k] * t + offset[k]) *
                     std::sin(std::numbers::pi * s);
        out.push_back(sample(force));
    }
    return out;
}

std::vector<Sample> SimulatedMpu6050::pose(const Vec3& direction, double seconds) {
    const Vec3 force = placed(direction) * options_.gravity;
    currentJump_ = drawOffsetJump();
    const auto count = static_cast<size_t>(std::llround(seconds * options_.rateHz));
    return samples(force, count);
}

CalibrationModel SimulatedMpu6050::truth() const {
    const Mat3 inverse = sensitivity_.inverse();
    const Eigen::SelfAdjointEigenSolver<Mat3> square(inverse.transpose() * inverse);
    CalibrationModel model;
    model.S = square.operatorSqrt();
    model.O = offset_;
    return model;
}

Vec3 meanReading(std::span<const Sample> samples, double scale) {
    Vec3 sum = Vec3::Zero();
    for (const Sample& sample : samples)
        sum += Vec3(sample.counts[0], sample.counts[1], sample.counts[2]);
    return sum * scale / static_cast<double>(std::max<size_t>(samples.size(), 1));
}

std::vector<Vec3> capturePoseMeans(SimulatedMpu6050& sensor, std::span<const Vec3> directions,
                                   double seconds) {
    std::vector<Vec3> means;
    means.reserve(directions.size());
    for (const Vec3& direction : directions)
        means.push_back(meanReading(sensor.pose(direction, seconds), sensor.options().scale));
    return means;
}

} // namespace accel::test
