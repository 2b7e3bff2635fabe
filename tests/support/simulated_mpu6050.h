// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "base/units.h"
#include "fit/model.h"
#include "sensor/sample.h"

namespace accel::test {

/*
 * The die temperature and what it does (PS-MPU-6000A section 6.2: zero-g
 * change +-35 mg for x, y and +-60 mg for z over 0-70 degC, i.e. up to 0.5,
 * 0.5, 0.9 mg/degC; sensitivity +-0.02 %/degC).  Time is the sensor's own
 * sample clock since power-on (construction):
 *   T(t) = ambient(t) + warmupRiseC (1 - exp(-t / warmupTauS))
 * with ambient(t) piecewise linear through ambientCurve (held after its last
 * point), or ambientC when the curve is empty.  With dT = T - referenceC:
 *   offset(T) = O + (offsetDriftMgPerC dT + offsetDriftMgPerC2 dT^2) g0 / 1000
 *   gain(T)   = 1 + sensitivityDriftPerC dT   (scales K f)
 * The defaults keep the die at the reference: no drift at all.
 */
struct ThermalOptions {
    static constexpr double kReferenceC = 25; // where K and O are the sensor's
    double ambientC = kReferenceC;
    std::vector<std::pair<double, double>> ambientCurve; // (seconds, degC), times increasing
    double warmupRiseC = 0;
    double warmupTauS = 300;
    Vec3 offsetDriftMgPerC = Vec3::Zero();
    Vec3 offsetDriftMgPerC2 = Vec3::Zero();
    double sensitivityDriftPerC = 0; // 2e-4 = 0.02 %/degC

    // A warm-up of riseC with the datasheet-edge drift of 0.5, 0.5,
    // 0.9 mg/degC and 0.02 %/degC.
    static ThermalOptions warmup(double riseC, double tauS);
};

/*
 * What the simulated sensor does besides the datasheet spread.  Defaults are
 * a linear sensor with noise only; realistic() adds what a hand-held
 * calibration on a real board meets.
 */
struct SensorOptions {
    uint64_t seed = 1;
    double gravity = kStandardGravity; // magnitude of the specific force at rest, m/s^2
    double scale = 0.000598;           // in_accel_scale at +-2 g, m/s^2 per count
    double fullScaleG = 2;             // rails at int16 limits; nonlinearity relative to this
    double rateHz = 50;
    double noiseDensityUg = 400; // ug / sqrt(Hz), datasheet
    double bandwidthHz = 21;     // DLPF setting: noise RMS = density * sqrt(bandwidth)
    // Quadratic nonlinearity per axis: the quadratic term at full scale as a
    // fraction of full scale (0.005: half the datasheet's +-0.5 % bound
    // against the best straight line).
    double nonlinearityFs = 0;
    double placementErrorDeg = 0; // each pose lands this far from the intended direction
    double offsetJumpMg = 0;      // each pose's offset differs from nominal by this much
    ThermalOptions thermal;

    static SensorOptions realistic(uint64_t seed);
};

/*
 * A simulated MPU6050 accelerometer for unit tests.  Its response is
 *   V = K f + k .* (K f)^2 + O + jump,  counts = clamp(round((V + noise) / scale))
 * with f the true specific force in the sensor frame.  K = I + E has the
 * datasheet spread: sensitivity within +-3 % (diagonal), cross-axis within
 * +-2 % (each off-diagonal entry independently, so K is not symmetric: it
 * includes the small rotation a static fit cannot see); O within +-50 mg per
 * axis; all drawn from the seed.
 */
class SimulatedMpu6050 {
public:
    explicit SimulatedMpu6050(const SensorOptions& options);

    /*
     * One static pose: the board is placed with its specific force along
     * direction (normalised here), missing it by the placement error; the
     * offset jumps (a new power cycle); then seconds of raw samples follow.
     */
    std::vector<Sample> pose(const Vec3& direction, double seconds);

    /*
     * The hand moving the board between two poses: the direction turns from
     * `from` to `to` over `seconds` while the hand adds motion of about
     * shakeMs2 (m/s^2 RMS, smooth, zero at both ends), the settling part a
     * still detector must drop.  Offset and placement are left alone.
     */
    std::vector<Sample> transition(const Vec3& from, const Vec3& to, double seconds,
                                   double shakeMs2 = 2.0);

    // count raw samples for an exact specific force (m/s^2), no placement error or jump.
    std::vector<Sample> samples(const Vec3& specificForce, size_t count);

    // The noise-free reading (m/s^2, before quantisation) for a specific force
    // and offset jump, at a die temperature (the reference: no drift).
    Vec3 expectedReading(const Vec3& specificForce, const Vec3& offsetJump = Vec3::Zero(),
                         double temperatureC = ThermalOptions::kReferenceC) const;

    // The die temperature at `seconds` after power-on, and at the next sample.
    double temperatureAt(double seconds) const;
    double temperature() const;
    // The offset (m/s^2) at a die temperature: offset() plus the thermal drift
    // (and the lasting change of setOffsetDrift()).
    Vec3 offsetAt(double temperatureC) const;
    // What TEMP_OUT reads for a temperature, as the driver's in_temp_offset
    // (12420) and in_temp_scale (2.941176 m degC) turn it back into degC.
    static double registerTemperature(double temperatureC);
    // Seconds since power-on of the next sample.
    double elapsedSeconds() const { return double(timestampNs_) * 1e-9; }

    /*
     * The calibration a perfect fit of this sensor's linear part recovers:
     * S = the symmetric positive-definite polar factor of K^-1, O = offset.
     * S (V - O) = R f for a rotation R, so |S (V - O)| = |f|.
     */
    CalibrationModel truth() const;

    const Mat3& sensitivity() const { return sensitivity_; } // K
    const Vec3& offset() const { return offset_; }
    const SensorOptions& options() const { return options_; }

    // A random offset jump of the configured size (m/s^2), from the sensor's own stream.
    Vec3 drawOffsetJump();

    /*
     * A lasting change of the offset (m/s^2) from now on, while streaming,
     * at every temperature (what age does, or a jump a test scripts; truth()
     * keeps the offset at the calibration, offsetAt() and so
     * expectedReading() and heldOutError() include it).
     */
    void setOffsetDrift(const Vec3& drift) { offsetDrift_ = drift; }
    const Vec3& offsetDrift() const { return offsetDrift_; }

private:
    Vec3 placed(const Vec3& direction);
    Sample sample(const Vec3& specificForce); // one noisy, quantised, timestamped reading
    int16_t quantise(double value) const;

    SensorOptions options_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> noise_;
    Mat3 sensitivity_;
    Vec3 offset_;
    Vec3 quadratic_; // k per axis, 1 / (m/s^2)
    Vec3 currentJump_ = Vec3::Zero();
    Vec3 offsetDrift_ = Vec3::Zero();
    int64_t timestampNs_ = 0;
};

// Mean of raw samples in m/s^2 (counts x scale): what the fit receives per pose.
Vec3 meanReading(std::span<const Sample> samples, double scale);

// One pose per direction, seconds each, reduced to its mean.
std::vector<Vec3> capturePoseMeans(SimulatedMpu6050& sensor, std::span<const Vec3> directions,
                                   double seconds);

} // namespace accel::test
