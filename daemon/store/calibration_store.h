// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "base/result.h"
#include "capture/capture.h"
#include "fit/gravity.h"
#include "fit/model.h"
#include "fit/thermal.h"
#include "fit/thermal_envelope.h"
#include "store/gyro_calibration.h"
#include "store/hardware_offsets.h"

/*
 * The calibration store: one small text file (by default
 * /etc/accelcal/calibration/calibration.conf) that holds the fitted S and O
 * with everything needed to judge whether it still applies (the full-scale
 * setting it was made at, the gravity used, the device) and its origin.
 *
 * The format is INI-like, versioned and meant to be read by people:
 *
 *   [calibration]
 *   format = accelcal-calibration/1
 *   id = 3f2a...
 *   device = mpu6050
 *   created = 2026-12-12T10:27:01.123456Z
 *   method = gauss-newton/9
 *   scale = 0.000598
 *   gravity = 9.80665
 *   temperature = 31.4
 *   S.row0 = 1.001 0.0002 -0.0001
 *   S.row1 = ...
 *   S.row2 = ...
 *   O = 0.05 -0.12 0.31
 *
 *   [metrics]
 *   residual_rms = 0.0012
 *
 * and, when part of O was moved into the chip's offset registers (the
 * daemon's hardware-offsets setting), a [hardware-offsets] section
 * (store/hardware_offsets.h).  Files without it read as before.
 *   [thermal]                  (optional: calib-wizard thermal's O(T))
 *   reference = 31.4           T0, degC: where the drift is zero
 *   range = 25.2 45.8          the temperatures it was fitted over, degC
 *   c1 = 0.0049 -0.0012 0.0088 m/s^2 per degC, per axis
 *   c2 = 0 0 0.00002           m/s^2 per degC^2 (0: linear on that axis)
 *
 * Older files have no [thermal] and stay valid.
 *   [gyro-thermal]             (optional: the gyro's bias b(T), the same keys:
 *                              c1, c2 in rad/s per degC and per degC^2)
 *
 * An accelcald from before [gyro-thermal] refuses a file that has it as
 * it refuses any unknown section (the store is then not applied, and said).
 *   [gyro]                     (optional: the gyro's bias, store/gyro_calibration.h)
 *
 * A file with [gyro] is format accelcal-calibration/2 (an accelcald that
 * reads /1 only refuses it rather than serving an uncorrected gyro); one
 * without it is written as /1, byte for byte as before, and both load.
 * A [gyro] with the gyro's scale and misalignment makes the file /3 (an
 * accelcald that reads up to /2 refuses it, by its format line); one
 * without them is written as /2, byte for byte as before.
 *
 * Numbers are written by base/number_format.h: locale-independent and
 * bit-exact on the way back.
 */
namespace accel {

inline constexpr std::string_view kCalibrationFormat = "accelcal-calibration/1";
inline constexpr std::string_view kCalibrationFormatV2 = "accelcal-calibration/2";
inline constexpr std::string_view kCalibrationFormatV3 = "accelcal-calibration/3";

struct CalibrationRecord {
    CalibrationModel model;
    double scale = 0;        // m/s^2 per count, the in_accel_scale the fit was made at
    double gravity = 0;      // m/s^2, the local g the fit was made for
    std::string device;      // IIO device name, e.g. "mpu6050"
    std::string method;      // how S and O were obtained, e.g. "gauss-newton/9"
    int64_t createdAtUs = 0; // µs since the Unix epoch (UTC)
    std::string id;          // opaque, unique per calibration
    // The die temperature (degC) the poses were captured at, their mean;
    // absent for a device without a temperature channel and in older files.
    std::optional<double> temperatureC;
    std::map<std::string, double> metrics; // residual_rms, conditioning, loo_rms, ...
    // Set when part of O lives in the chip's offset registers: O is then the
    // residual with hardwareOffsets->written in them.
    std::optional<HardwareOffsets> hardwareOffsets;
    // The offset's drift with temperature (fit/thermal.h), when recorded.
    std::optional<ThermalDrift> thermal;
    // Set by parseCalibration() only, never stored: why the file's [thermal]
    // model was not taken (its correction exceeds the chip's datasheet
    // envelope, fit/thermal_envelope.h).  The static calibration stands.
    std::string thermalRefused;
    // The gyro's bias from the still poses (format /2), when the device has one.
    std::optional<GyroCalibration> gyro;
    // The gyro's bias against temperature, b(T) in rad/s ([gyro-thermal],
    // calib-wizard thermal), and, as thermalRefused, why a loaded one was
    // not taken.
    std::optional<ThermalDrift> gyroThermal;
    std::string gyroThermalRefused;
};

// The largest drift coefficients a stored O(T) may have: ten times the
// datasheet's worst (0.9 mg/degC); more is a broken recording, not a sensor.
inline constexpr double kMaxThermalDriftPerC = 9.0 * kMilliG;  // m/s^2 per degC
inline constexpr double kMaxThermalDriftPerC2 = 0.9 * kMilliG; // m/s^2 per degC^2
// The same for the gyro's b(T): ten times the datasheet's +-20 deg/s over
// -40..85 degC (0.16 deg/s per degC), 1.6 deg/s per degC and 0.16 deg/s
// per degC^2, in rad/s.
inline constexpr const char* kGyroThermalSection = "gyro-thermal";
inline constexpr double kMaxGyroThermalDriftPerC = 1.6 * kThermalDegreePerSecond;
inline constexpr double kMaxGyroThermalDriftPerC2 = 0.16 * kThermalDegreePerSecond;

// Parses the text of a calibration file and validates it (without a device
// scale).  Errors name the line: "line 7: S.row1: expected 3 numbers".  A
// [thermal] or [gyro-thermal] model beyond the chip's datasheet envelope
// (written before the fit was bounded, or by hand) is dropped, not applied,
// and thermalRefused (gyroThermalRefused) says why: the calibration itself
// is kept.
Result<CalibrationRecord> parseCalibration(std::string_view text);

// The file's text; parseCalibration(formatCalibration(r)) gives r back exactly.
std::string formatCalibration(const CalibrationRecord& record);

// Reads and parses `path`.  A missing file gives code -ENOENT.
Result<CalibrationRecord> loadCalibration(const std::string& path);

/*
 * Writes `record` to `path` atomically: a temporary file in the same
 * directory, written in full and fsync'ed, renamed over `path`, then the
 * directory fsync'ed.  On any failure (read-only directory, disk full, ...)
 * the previous file is left untouched and the temporary file removed.
 * The record is validated first; an invalid record is never written.
 */
Result<void> saveCalibration(const std::string& path, const CalibrationRecord& record);

// Numbers finite, S symmetric positive-definite, scale and gravity positive,
// a temperature (if any) within kDieTemperatureMinC..MaxC, a thermal model
// (if any) within the chip's datasheet envelope everywhere it is applied
// (checkThermalEnvelope(), the fit's own bound), and, when
// `deviceScale` is given, the scale equal to it (relative 1e-6).
Result<void> validateCalibration(const CalibrationRecord& record,
                                 std::optional<double> deviceScale = std::nullopt);

// A fresh random id (32 hex digits) and the current time, for new records.
std::string newCalibrationId();
int64_t currentTimeUs();

// ISO 8601 UTC with microseconds, "2026-12-12T10:27:01.123456Z", and back.
std::string formatTimestampUs(int64_t usSinceEpoch);
std::optional<int64_t> parseTimestampUs(std::string_view text);

} // namespace accel
