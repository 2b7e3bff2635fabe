// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "base/result.h"
#include "bus/device_state.h"
#include "fit/thermal.h"
#include "sensor/reading.h"
#include "session/calibration_committer.h"
#include "store/calibration_history.h"

namespace accel {

// What the Sensor interface shows about the device; pushed by the daemon.
struct SensorStatus {
    std::string device;
    std::string uri;
    DeviceState state = DeviceState::NoDevice;
    double sampleRate = 0; // Hz, as the driver runs
    double scale = 0;      // m/s^2 per count
    std::string readingsSocket;
};

// The calibration in effect, as the Sensor interface shows it.
struct CalibrationStatus {
    bool calibrated = false;
    std::array<double, 9> matrix{1, 0, 0, 0, 1, 0, 0, 0, 1}; // S, row-major
    std::array<double, 3> offset{};                          // O, m/s^2
    uint64_t calibratedAtUs = 0;                             // 0 when not calibrated
    double gravity = 0; // m/s^2: the calibration's, else the configured local g
    // The g a new session uses when Start gives none, and where it comes
    // from: "value" (gravity =), "location" (latitude/altitude) or
    // "standard" (nothing configured: kStandardGravity, base/units.h).
    double configuredGravity = 0;
    std::string gravitySource = "standard";
    std::string id;    // empty when not calibrated
    std::string error; // why a stored calibration was not loaded, or empty
    // The die temperature the calibration was made at, degC; NaN: unknown
    // (uncalibrated, no temperature channel, or an older store).
    double temperatureC = std::numeric_limits<double>::quiet_NaN();
    // The gyro's K (3) and T (9, row-major) applied, W = T K (v - b); empty
    // when the calibration has none (the gyro is in the chip's own axes).
    std::vector<double> gyroScale;
    std::vector<double> gyroMisalignment;
};

/*
 * The drift watch (drift/drift_estimator.h), as the Sensor interface shows
 * it: the RMS of |a| - g over the board's natural rests with the calibration
 * in effect, and what that figure rests on.
 */
struct DriftStatus {
    double driftMg = std::numeric_limits<double>::quiet_NaN(); // NaN until known
    uint32_t stillPeriods = 0;                                 // rests it rests on
    uint32_t orientations = 0;                                 // their orientations
    uint64_t sinceUs = 0; // the oldest of them, µs since the epoch (0: none)
    double boundMg = 0;   // recalibration is advised above this (drift-bound)
    std::string advice;   // why recalibration is advised; "" until it is

    bool operator==(const DriftStatus&) const = default;
};

// One point of the drift watch's estimate over time (Sensor.DriftHistory):
// when it took this value (µs since the epoch) and the value, mg.
struct DriftPoint {
    uint64_t atUs = 0;
    double rmsMg = 0;
    bool operator==(const DriftPoint&) const = default;
};

/*
 * The gyro's bias (issue 24), as the Sensor interface shows it: what is
 * subtracted from the gyro readings now, where it comes from, and the
 * estimate from the board's natural rests (drift/gyro_bias_estimator.h).
 */
struct GyroBiasStatus {
    std::array<double, 3> bias{}; // rad/s, subtracted from every gyro reading
    // "estimate" (the rests'), "calibration" (the store's [gyro]) or "none".
    std::string source = "none";
    std::array<double, 3> estimate{std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::quiet_NaN()}; // rad/s; NaN: none
    uint32_t estimateRests = 0; // the rests that agree on it
    // The calibration's [gyro-thermal] b(T) is applied at each sample's
    // temperature.
    bool thermal = false;

    bool operator==(const GyroBiasStatus&) const = default;
};

/*
 * What the bus layer asks of the daemon: the seam between the D-Bus face
 * and the sample pipeline, so that the bus objects never touch the device,
 * the store or the socket themselves.
 */
class CalibratorController : public CalibrationCommitter {
public:
    // The newest sample, corrected and raw; nullopt while there is no device.
    virtual std::optional<Reading> latestReading() const = 0;

    // GetReading: the newest sample, now or, while the daemon is idle (the
    // sensor off), once the sensor has started again; nullopt when there is
    // none (no device, or it did not start in time).  Counts as a use of
    // the sensor (the idle time starts again).
    using ReadingDone = std::function<void(std::optional<Reading>)>;
    virtual void requestReading(ReadingDone done) = 0;

    // (commitCalibration(), from CalibrationCommitter, stores a new one.)

    // Back to the identity (uncalibrated): the stored file is removed, the
    // calibration it held stays in the history.
    virtual void resetCalibration(Completion done) = 0;

    /*
     * Stores `drift` (calib-wizard thermal's O(T), or the gyro's b(T) for
     * `sensor` Gyroscope) with the calibration in effect and applies it;
     * nullopt removes it.  Fails InvalidState when there is no calibration
     * to attach it to, InvalidArgs when the store refuses it.
     */
    virtual void setThermalDrift(ThermalSensor sensor, std::optional<ThermalDrift> drift,
                                 Completion done) = 0;

    // The history (newest first) and the files in it that were skipped.
    virtual HistoryListing calibrationHistory() const = 0;
    // The drift watch's estimate over time against the calibration in use,
    // oldest first (service/drift_trail.h: bounded).
    virtual std::vector<DriftPoint> driftHistory() const = 0;
    // Makes the history's entry `id` (or unique prefix) the calibration in
    // use, as a Save would; InvalidArgs when there is no such entry.
    virtual void restoreCalibration(const std::string& id, Completion done) = 0;
};

} // namespace accel
