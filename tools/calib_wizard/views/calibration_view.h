// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/units.h"        // kMilliG
#include "capture/calibrate.h" // modelToJson()
#include "fit/model.h"

namespace accel::cli {

/*
 * A calibration as every --json output of calib-wizard shows it (status,
 * show, history; docs/json.md): one writer, snake_case keys.  Filled from
 * the Sensor interface's properties or from a ListHistory entry.
 */
struct CalibrationSummary {
    bool calibrated = false;
    std::string id;
    std::string device;
    std::string method;       // empty when the source does not say
    uint64_t createdAtUs = 0; // 0: never
    double scale = 0;         // m/s^2 per count
    double gravity = 0;       // m/s^2
    std::optional<CalibrationModel> model;
    nlohmann::json metrics = nlohmann::json::object();
    std::string error;                  // why a stored calibration is not applied
    std::optional<double> temperatureC; // the die's during the poses, when known
};

// The numbers of a calibration as every --json output writes them (fit's
// report, check's "calibration" too): "S" (3 rows of 3), "O" (3, m/s^2),
// "g" (m/s^2) and "scale" (m/s^2 per count).
nlohmann::json calibrationFields(const CalibrationModel& model, double gravity, double scale);

// calibrationFields() and {"calibrated", "id", "device", "calibrated_at"
// (ISO 8601 UTC), "calibrated_at_us", ["method"], ["metrics"], ["error"]};
// S and O only when there is a model.
nlohmann::json calibrationToJson(const CalibrationSummary& calibration);
CalibrationSummary calibrationFromSensor(const nlohmann::json& sensorProperties);
CalibrationSummary calibrationFromHistoryEntry(const nlohmann::json& entry);

// "S = [ ... ]" rows and the offset, in fixed columns.
std::vector<std::string> formatModel(const CalibrationModel& model);

// S (3x3 nested or 9 row-major) and O (3) from a report or a bus reply.
// Its writer is capture's modelToJson() (capture/calibrate.h).
std::optional<CalibrationModel> modelFromJson(const nlohmann::json& object);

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
