// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <numbers>
#include <optional>
#include <string>
#include <string_view>

#include "fit/gravity.h"
#include "fit/model.h"

namespace accel {

// The two things a thermal model (fit/thermal.h) corrects on the MPU6050:
// the accelerometer's zero-g offset (m/s^2) and the gyro's zero-rate bias
// (rad/s, issue 24).  The model and its fit are the same for both.
enum class ThermalSensor { Accelerometer, Gyroscope };

/*
 * What a model corrects, in words and units for people, and the limits of
 * the fit that are the quantity's rather than the chip's.  Figures inside
 * are SI (m/s^2 or rad/s); messages say them in `unit`.
 */
struct ThermalQuantity {
    std::string_view what; // "offset", "bias": "the x offset by 43.0 mg"
    std::string_view unit; // "mg", "deg/s"
    double perUnit = 1;    // SI per `unit`
    int digits = 1;        // decimals of a figure in `unit`
    // A slope beyond this (SI per degC) is not the chip's drift: something
    // else moved.  About twice the datasheet's worst.
    double plausibleSlope = 0;
    // Held-out scatter (SI) beyond which the board cannot have been still.
    double stillResidual = 0;
};

// One deg/s in rad/s: gyro figures are said in deg/s.
inline constexpr double kThermalDegreePerSecond = std::numbers::pi / 180;

// The accelerometer's: 0.9 mg/degC at worst; 10 mg of scatter is a hundred
// times the noise of a bin.
inline constexpr ThermalQuantity kAccelOffsetQuantity{"offset", "mg",          kMilliG,
                                                      1,        2.0 * kMilliG, 0.098};
// The gyro's: 0.16 deg/s per degC on average over the datasheet's range;
// 0.5 deg/s of scatter is some 250 times the noise of a 10 s mean (0.05 deg/s
// RMS at 100 Hz) and beyond any rest the still detector passes.
inline constexpr ThermalQuantity kGyroBiasQuantity{"bias",
                                                   "deg/s",
                                                   kThermalDegreePerSecond,
                                                   2,
                                                   0.5 * kThermalDegreePerSecond,
                                                   0.5 * kThermalDegreePerSecond};

/*
 * What a chip's datasheet allows its zero-g offset or zero-rate bias to
 * move by with temperature: a thermal model whose correction exceeds this
 * anywhere it is applied claims more drift than the part can have, so it is
 * refused (issue 26).  One row per chip and sensor, each with its source.
 */
struct ThermalEnvelope {
    std::string_view chip;
    ThermalSensor sensor = ThermalSensor::Accelerometer;
    // Largest change, SI per axis (m/s^2 or rad/s), over fromC..toC.
    Vec3 maxOffsetChange = Vec3::Zero();
    double fromC = 0;
    double toC = 0;
    std::string_view source;
    ThermalQuantity quantity = kAccelOffsetQuantity;
};

// The table.  The MPU6050 is the part accelcald drives; its datasheet gives
// the zero-g level change over 0..70 degC and the ZRO variation over
// -40..85 degC.
inline const ThermalEnvelope kThermalEnvelopes[] = {
    {"mpu6050", ThermalSensor::Accelerometer, Vec3(35 * kMilliG, 35 * kMilliG, 60 * kMilliG), 0, 70,
     "MPU-6000/6050 Product Specification PS-MPU-6000A-00 rev 3.4, section 6.2: zero-g "
     "output change over 0..70 degC, +-35 mg X/Y, +-60 mg Z",
     kAccelOffsetQuantity},
    {"mpu6050", ThermalSensor::Gyroscope, Vec3::Constant(20 * kThermalDegreePerSecond), -40, 85,
     "MPU-6000/6050 Product Specification PS-MPU-6000A-00 rev 3.4, section 6.1: ZRO variation "
     "over -40..85 degC, +-20 deg/s",
     kGyroBiasQuantity},
};

/*
 * The row of `device` (an IIO name such as "mpu6050", case as given) and
 * `sensor`; the MPU6050's when the device is unknown: it is the only part
 * the daemon drives, and its rows are the ones any thermal model is held to.
 */
const ThermalEnvelope& thermalEnvelopeFor(std::string_view device,
                                          ThermalSensor sensor = ThermalSensor::Accelerometer);

} // namespace accel
