// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>

#include "metrics/metrics_snapshot.h"

/*
 * accelcald's metrics as the Prometheus text exposition format (0.0.4), the
 * format node exporter's textfile collector reads: a HELP and a TYPE line
 * before each family, stable names with their unit (accelcal_..._seconds,
 * _celsius, _meters_per_second_squared, counters ending _total), no
 * timestamps (the collector refuses them).  A value that is not known (no
 * calibration, no temperature, no rest seen) is left out rather than
 * written as NaN, so that "absent" means "unknown" in every query.
 * docs/metrics.md lists the metrics.
 */
namespace accel {

// The sensor states written as one gauge each (1 for the current one);
// a state outside this list is written too, after them.
inline constexpr std::string_view kMetricsSensorStates[] = {"streaming", "idle", "no-device",
                                                            "error"};

std::string formatMetrics(const MetricsSnapshot& snapshot);

// A label value as the format wants it: \\, \" and \n escaped, other control
// bytes and non-ASCII bytes replaced by '?' (the values come from files),
// at most 128 bytes.
std::string escapeLabelValue(std::string_view value);

} // namespace accel
