// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"
#include "fit/model.h"
#include "fit/thermal_envelope.h"

namespace accel {

/*
 * The offset's drift with temperature, O(T).  The MPU6050's zero-g level
 * moves by up to +-35 mg (X, Y) and +-60 mg (Z) over 0-70 degC (datasheet
 * PS-MPU-6000A 6.2): 0.5 and 0.9 mg/degC, ten times the calibration's own
 * error for a board that warms by 15 degC after power-on.  A calibration
 * holds O at the temperature it was made at, T0; this is what to add to it
 * at another temperature:
 *
 *     O(T) = O + d(T),   d(T) = c1 (T - T0) + c2 (T - T0)^2   per axis.
 *
 * Outside [minC, maxC] d is held at its value at the edge: a quadratic
 * extrapolated by 20 degC is a guess, a held value an honest bound.
 *
 * Bounded by the evidence (issue 26): the fit keeps curvature only when the
 * recording reaches T0 (within kThermalTieC), so that d(T0) = 0 is tied by
 * a measurement at T0.  A recording that does not reach T0 gets a straight
 * line through T0 with the recorded slope: between T0 and the recording the
 * correction grows linearly, never by an extrapolated curvature.  Whatever
 * the fit, a model whose correction anywhere in [minC, maxC] exceeds the
 * chip's datasheet envelope (fit/thermal_envelope.h) is refused, by the fit
 * and by the daemon when it loads a stored one.
 */
struct ThermalDrift {
    double referenceC = 0; // T0, where d is zero: the calibration's temperature
    // Per axis {c1, c2}, per degC and per degC^2 (c2 = 0 where linear), in
    // the unit of what it corrects: m/s^2 for the accelerometer's offset,
    // rad/s for the gyro's bias (ThermalSensor, fit/thermal_envelope.h).
    std::array<std::array<double, 2>, 3> coefficients{};
    std::array<unsigned, 3> degree{1, 1, 1};
    double minC = 0; // the temperatures it was fitted over
    double maxC = 0;

    Vec3 offsetAt(double temperatureC) const;
    /*
     * What to add at a sample's temperature T to a value measured at
     * `baseC`: d(T) - d(baseC) (baseC NaN: d(T), the model's own reference);
     * zero when T is not a number (a sample without a temperature).
     */
    Vec3 changeSince(double baseC, double temperatureC) const;
    // Per axis, the largest |offsetAt(T) - offsetAt(referenceC)| over every
    // T (the held edges included): the most the model ever corrects.
    Vec3 largestCorrection() const;
    // Where that largest correction is reached, per axis.
    Vec3 largestCorrectionAtC() const;
};

// A recording within this of T0 measures the offset there (a still period
// at the calibration's temperature): the model is tied to it.
inline constexpr double kThermalTieC = 1.0;

/*
 * Nullopt when the drift stays within the envelope everywhere it is applied;
 * otherwise a sentence naming the axis, the correction, where, and the
 * datasheet's limit with its source.
 */
std::optional<std::string> checkThermalEnvelope(const ThermalDrift& drift,
                                                const ThermalEnvelope& envelope);

struct ThermalSample {
    double temperatureC = 0;
    // m/s^2 (or the gyro's rad/s), the board still in one orientation.
    Vec3 acceleration = Vec3::Zero();
};

struct ThermalFitOptions {
    double minSpanC = 10; // less than this does not determine a slope well enough
    double binC = 0.25;   // samples are averaged per bin of this width first
    unsigned folds = 5;   // interleaved folds of bins for the held-out choice
    // The quadratic term is kept only where it lowers the held-out error of
    // the linear model by more than this fraction: noise always looks a
    // little curved.
    double quadraticGain = 0.1;
    // Held-out residual (SI) beyond which the board cannot have been still;
    // 0: the quantity's (ThermalQuantity::stillResidual, 10 mg or 0.5 deg/s).
    double maxResidual = 0;
    // The chip whose datasheet envelope bounds the model (thermal_envelope.h),
    // and which of its sensors the samples are of: the units of messages and
    // the envelope follow.
    std::string device = "mpu6050";
    ThermalSensor sensor = ThermalSensor::Accelerometer;
};

struct ThermalFit {
    ThermalDrift drift;
    double spanC = 0;
    size_t samples = 0; // used
    size_t dropped = 0; // not finite
    size_t bins = 0;
    // RMS error at the bins each fold did not see, SI per axis: holding
    // the offset constant (what no compensation leaves), and with d(T).
    Vec3 heldOutUncompensated = Vec3::Zero();
    Vec3 heldOutCompensated = Vec3::Zero();
    // The recording reached the calibration's temperature (kThermalTieC):
    // the offset at T0 is measured, not extrapolated.
    bool tied = false;
    double recordedLowC = 0, recordedHighC = 0;
    std::vector<std::string> warnings;
};

/*
 * Fits d(T) from a thermal recording: the board at rest in any one
 * orientation while its temperature changes by at least minSpanC.  In one
 * orientation a constant per axis (gravity's component) is fitted beside
 * d; the axis along gravity also folds its sensitivity drift (up to
 * 0.02 %/degC, 0.2 mg/degC at 1 g) into d, which is right in that
 * orientation and off by at most that much in the others.  The gyro's
 * samples (options.sensor Gyroscope, rad/s) fit its bias b(T) the same
 * way: the constant is the bias at T0, d its change.
 *
 * Fails (InvalidArgs) when the span is too small, too few bins are filled,
 * the residual shows the board moved, or the model exceeds the chip's
 * datasheet envelope (the message says why and what recording would do).
 */
Result<ThermalFit> fitThermalDrift(std::span<const ThermalSample> samples, double referenceC,
                                   const ThermalFitOptions& options = {});

} // namespace accel
