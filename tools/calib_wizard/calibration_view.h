// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/gravity.h" // kMilliG
#include "fit/model.h"

namespace accel::cli {

// "S = [ ... ]" rows and the offset, in fixed columns.
std::vector<std::string> formatModel(const CalibrationModel& model);

// S (3x3 nested or 9 row-major) and O (3) from a report or a bus reply.
std::optional<CalibrationModel> modelFromJson(const nlohmann::json& object);
nlohmann::json modelToJson(const CalibrationModel& model);

// The numbers of the array `key` of a JSON object (a status or show
// document); anything else in it is skipped.
std::vector<double> jsonNumbers(const nlohmann::json& object, const char* key);

// From the Sensor interface's Matrix (9, row-major) and Offset (3).
std::optional<CalibrationModel> modelFromArrays(const std::vector<double>& matrix,
                                                const std::vector<double>& offset);

/*
 * How much readings change when `after` replaces `before`: the difference
 * between the two corrections of the same raw reading, over raw readings
 * that `after` maps onto the sphere |A| = g, in m/s^2.  This is what a user
 * of the readings sees, unlike a difference of matrix entries.
 */
struct CalibrationChange {
    double rms = 0;
    double max = 0;
};
CalibrationChange compareModels(const CalibrationModel& before, const CalibrationModel& after,
                                double gravity);

} // namespace accel::cli
