// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/thermal.h"
#include "fit/thermal_envelope.h"

namespace accel::cli {

// Where a thermal recording stands, for the progress line.
struct ThermalProgress {
    double temperatureC = 0; // the latest interval's
    double lowC = 0, highC = 0;
    double wantedC = 10;                 // --min-span
    std::optional<double> ratePerMinute; // degC/min, over the last minute
    size_t intervals = 0;
    size_t discarded = 0; // intervals lost to motion or another orientation
};

/*
 * Seconds until the span reaches wantedC at the current rate: warming
 * extends it upwards from lowC, cooling downwards from highC.  nullopt when
 * the rate is unknown or too small to say (the span grows only while the
 * temperature changes); 0 once reached.
 */
std::optional<double> thermalSecondsLeft(const ThermalProgress& p);

// "31.20 degC, span 6.20 of 10 degC [####------]  62%, +0.45 degC/min,
// about 9 min left; 123 intervals"
std::string formatThermalProgress(const ThermalProgress& p);

// The fit for people: per axis the model and what it removes on the
// recording it did not fit (held out), then the warnings; in mg for the
// accelerometer's offset, in deg/s for the gyro's bias.
std::vector<std::string> formatThermalFit(const ThermalFit& fit, size_t intervals,
                                          const ThermalQuantity& q = kAccelOffsetQuantity);

// {"drift": {reference_c, min_c, max_c, axes: [...]}, "span_c", "bins",
//  "held_out_before_mg", "held_out_after_mg", ...}; the command adds its own.
// The gyro's keys end in _deg_s instead of _mg.
nlohmann::json thermalFitToJson(const ThermalFit& fit, size_t intervals,
                                const ThermalQuantity& q = kAccelOffsetQuantity);

/*
 * The gyro's half of a recording (accelcal-thermal/2, issue 24): the same
 * fit of its uncorrected means, b(T) in rad/s, bounded by its own envelope.
 * Nothing recorded (a /1 recording, a board without a gyro): `recorded`
 * false; refused: `refused` says why, in words, and the accelerometer's
 * model stands alone.
 */
struct GyroThermalOutcome {
    bool recorded = false;
    std::optional<ThermalFit> fit;
    std::string refused;
};
GyroThermalOutcome fitGyroThermal(std::span<const ThermalSample> gyro, double referenceC,
                                  ThermalFitOptions options);
std::vector<std::string> formatGyroThermal(const GyroThermalOutcome& gyro, size_t intervals);
// thermalFitToJson() in deg/s with "status" "ok", {"status": "rejected",
// "reason"} or null (nothing recorded): the report's "gyro".
nlohmann::json gyroThermalToJson(const GyroThermalOutcome& gyro, size_t intervals);

} // namespace accel::cli
