// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/capture.h"
#include "fit/model.h"
#include "fit/thermal.h"
#include "store/calibration_history.h"

/*
 * What `calib-wizard report` draws, gathered from the documents calib-wizard
 * already writes (fit/check/show/status/history --json, a capture) or reads
 * from accelcald.  Pure: tests build it from JSON.  Figures in mg
 * (kMilliG), directions as unit vectors in the sensor's frame.
 */
namespace accel::cli {

struct ReportPose {
    std::string label;
    double beforeMg = 0; // |V| - g, uncalibrated
    double afterMg = 0;  // |S (V - O)| - g
    Vec3 direction = Vec3::UnitZ();
};

struct ReportChecked {
    std::string label;
    double errorMg = 0;
    Vec3 direction = Vec3::UnitZ();
};

struct ReportHistoryEntry {
    std::string id, method;
    uint64_t createdAtUs = 0;
    bool current = false;
};

// The gyro's zero-rate bias, rad/s, and where it comes from.
struct ReportGyro {
    Vec3 biasRadS = Vec3::Zero();
    std::optional<Vec3> stderrRadS; // its standard error, when known
    std::string from;               // "the calibration, 9 still poses", ...
};

struct ReportData {
    std::string source; // where the calibration came from, for the title
    std::string id, method, device;
    uint64_t createdAtUs = 0;
    std::optional<CalibrationModel> model;
    double gravity = 0, scale = 0;
    std::vector<ReportPose> poses;
    std::vector<ReportChecked> checked;
    std::optional<double> leaveOneOutMg, heldOutMg; // RMS
    std::optional<ThermalDrift> thermal;
    std::vector<std::pair<double, double>> thermalPoints; // degC, |offset change| mg
    std::optional<double> driftMg;
    double driftBoundMg = 0;
    unsigned driftOrientations = 0;
    // The estimate over time (Sensor.DriftHistory): µs since the epoch, mg;
    // oldest first, drawn up to driftNowUs (when the report was made).
    std::vector<std::pair<uint64_t, double>> driftTrail;
    uint64_t driftNowUs = 0;
    std::vector<ReportHistoryEntry> history;
    std::optional<ReportGyro> gyro;
};

// S, O, g, scale and the figures of a fit, check or show --json document
// (check's calibration is under "calibration"); its poses (fit), checked
// orientations (check) and gyro bias (fit --gyro).  nullopt with a reason
// when it is none of them.
std::optional<std::string> addCalibrationDocument(ReportData& data, const nlohmann::json& doc);

// accelcald's store file (store/calibration_store.h, parsed and validated
// by its own parser): S, O, g, scale, the fit's figures, the thermal model
// and the gyro's bias that it holds.
void addStoreRecord(ReportData& data, const CalibrationRecord& record);

// The history kept beside a store file (newest first); the entry of the
// calibration added is the one marked in use.
void addStoreHistory(ReportData& data, const std::vector<HistoryEntry>& entries);

// The Sensor's GyroBias and GyroBiasSource properties (readProperties()),
// when accelcald has them and subtracts a bias.
void addGyroProperties(ReportData& data, const nlohmann::json& sensor);

// The orientations a check --json document scored, and their RMS.
void addCheckDocument(ReportData& data, const nlohmann::json& doc);

// The poses of a capture, scored with the calibration already added.
void addCapture(ReportData& data, const Capture& capture);

// Sensor.DriftHistory's points (µs, mg) and the time of the report: kept
// in time order, finite, at most a thousand.
void addDriftTrail(ReportData& data, const std::vector<std::pair<uint64_t, double>>& points,
                   uint64_t nowUs);

// status --json's "drift", history --json's "history".
void addDrift(ReportData& data, const nlohmann::json& drift);
void addHistory(ReportData& data, const nlohmann::json& history);

// A thermal --json document's "drift" (reference_c, min_c, max_c, axes).
std::optional<std::string> addThermalDocument(ReportData& data, const nlohmann::json& doc);

} // namespace accel::cli
