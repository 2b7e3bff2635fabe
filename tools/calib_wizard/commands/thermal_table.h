// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "capture/capture.h"
#include "capture/pose_samples.h"
#include "clients/exit_code.h"
#include "fit/thermal.h"

namespace accel::cli {

/*
 * The input of `calib-wizard thermal --fit FILE` (no daemon): the project's
 * own recording (accelcal-thermal/2 or /1, thermal_recording.h: means in
 * m/s^2, and the gyro's in rad/s in /2),
 * or a plain table, CSV or whitespace-separated, whose first line (after
 * '#' comments) names the acceleration columns (ax/ay/az, accel_x..z or
 * x/y/z) and the temperature column (temp_c, temperature, temperature_c,
 * temp, die_temp), in degC; other columns are ignored.  The table's unit is
 * chosen as `fit` chooses it (resolveUnits(): stated with --units, or
 * detected from |v|, counts times --scale), and each row passes the rule of
 * every pose (pose_samples.h): a row that is short, not numbers, out of the
 * sensor's range or at an impossible temperature is dropped and counted.
 * The file is read like any input from outside (openRegularFile: no FIFO,
 * no link), at most kMaxCaptureFileBytes.
 */
struct ThermalInputOptions {
    std::optional<CaptureUnits> units;
    std::optional<double> scale; // m/s^2 per count, for counts
    std::optional<double> countOffset;
};

struct ThermalInput {
    std::vector<ThermalSample> samples; // m/s^2 and degC
    // The gyro's uncorrected means, rad/s and degC (accelcal-thermal/2 only).
    std::vector<ThermalSample> gyroSamples;
    std::string format; // "accelcal-thermal/2", "accelcal-thermal/1" or "table"
    std::string device; // a recording's; empty for a table
    CaptureUnits units = CaptureUnits::MetresPerSecond2;
    double scale = 1; // m/s^2 per unit of the values
    size_t rows = 0;  // data rows read (intervals of a recording)
    size_t malformed = 0;
    size_t outOfRange = 0; // beyond the sensor's range, or the die's
    std::string firstDropped;
    std::vector<std::string> notes; // what was assumed (the unit), what was dropped
};

Outcome<ThermalInput> parseThermalTable(std::string_view text, const std::string& name,
                                        const ThermalInputOptions& options);
Outcome<ThermalInput> loadThermalInput(const std::string& path, const ThermalInputOptions& options);

struct Options;
// thermal --fit FILE (thermal_offline.cpp): fit, report, --json, --format px4.
Outcome<void> thermalFitOffline(const Options& options);

} // namespace accel::cli
