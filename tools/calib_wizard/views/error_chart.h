// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/thermal.h"
#include "views/check_view.h"

/*
 * The per-pose error of check, fit and thermal as a compact text chart: one
 * line per pose (or axis), a bar as long as |error| against the largest,
 * the value in mg.  Block characters (eighths) on a UTF-8 locale, '#'
 * otherwise; within 80 columns.  Printed only for a person: stdout a
 * terminal and no --json.
 */
namespace accel::cli {

struct ChartBar {
    std::string label;
    double mg = 0;
};

std::vector<std::string> errorChartLines(std::string_view title, const std::vector<ChartBar>& bars,
                                         bool unicode, size_t width = 80);

// LC_ALL, else LC_CTYPE, else LANG names a UTF-8 codeset.
bool localeIsUtf8();

void printErrorChart(bool json, std::string_view title, const std::vector<ChartBar>& bars);

// check's orientations; fit's poses (its report's "residual"); thermal's
// axes, held out, compensated.
std::vector<ChartBar> chartBars(const std::vector<ScoredOrientation>& scored);
std::vector<ChartBar> chartBars(const nlohmann::json& fitReport);
std::vector<ChartBar> chartBars(const ThermalFit& fit);

} // namespace accel::cli
