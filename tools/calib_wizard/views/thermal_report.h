// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/thermal.h"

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
// recording it did not fit (held out), then the warnings.
std::vector<std::string> formatThermalFit(const ThermalFit& fit, size_t intervals);

// {"drift": {reference_c, min_c, max_c, axes: [...]}, "span_c", "bins",
//  "held_out_before_mg", "held_out_after_mg", ...}; the command adds its own.
nlohmann::json thermalFitToJson(const ThermalFit& fit, size_t intervals);

// The largest axis's held-out RMS, mg: what the report leads with.
double worstHeldOutMg(const Vec3& perAxis);

} // namespace accel::cli
