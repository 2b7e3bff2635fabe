// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "fit/model.h"
#include "fit/thermal.h"
#include "sensor/reading.h"
#include "sensor/sample.h"

namespace accel {

/*
 * From a driver sample to a reading, the one place where it happens:
 * V = counts x in_accel_scale, A = S (V - O), and, when asked for, the
 * driver's in_accel_mount_matrix applied on top (it rotates the sensor's
 * frame into the board's; the calibration itself is in the sensor's frame).
 * The gyro's counts become rad/s less the calibrated bias, in the sensor's
 * frame (the mount matrix is the accelerometer's).
 */
struct Correction {
    double scale = 0; // in_accel_scale, m/s^2 per count
    CalibrationModel model;
    // Row-major, as the driver's attribute lists it; applied only when set.
    const std::array<double, 9>* mountMatrix = nullptr;
    /*
     * Thermal compensation (calib-wizard thermal), when set: O becomes
     * O + d(T) - d(Tcal) at each sample's die temperature T, Tcal being the
     * temperature O was fitted at (NaN: the drift's own reference, where d is
     * zero).  A sample without a temperature is corrected with O alone.
     */
    const ThermalDrift* thermal = nullptr;
    double calibrationTemperatureC = std::numeric_limits<double>::quiet_NaN();
    // The gyro's T K ([gyro] scale and misalignment), applied once the bias
    // is off: W = T K (v - b), the accelerometer's axes.  Unset: the chip's.
    std::optional<Mat3> gyroAxes;
    // The gyro: W = counts x in_anglvel_scale - bias (rad/s); 0: no gyro,
    // null bias: none calibrated (the readings are then the chip's own).
    double gyroScale = 0;
    const Vec3* gyroBias = nullptr;
    /*
     * The gyro's bias against temperature ([gyro-thermal]), when set: the
     * bias subtracted becomes b + d(T) - d(Tb) at each sample's die
     * temperature T, Tb being the temperature the bias in use was measured
     * at, or referred to (GyroBiasWatch::biasTemperatureC()).  A sample
     * without a temperature gets b alone.
     */
    const ThermalDrift* gyroThermal = nullptr;
    double gyroBiasTemperatureC = std::numeric_limits<double>::quiet_NaN();

    Reading apply(const Sample& sample, uint64_t seq) const;
};

} // namespace accel
