// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>

#include "bus/calibrator_controller.h"
#include "drift/drift_estimator.h"
#include "sensor/reading.h"
#include "service/calibration_state.h"
#include "service/drift_trail.h"
#include "store/daemon_config.h"

namespace accel {

/*
 * The drift watch over the calibration in effect (drift/drift_estimator.h)
 * and the offset refinement it feeds (refine-offset): what the daemon does
 * with the corrected readings besides sending them.  The daemon says when
 * the calibration changes (follow) and when the stream stops (endRest);
 * what the watch shows and saves goes out through its hooks, so this class
 * knows neither the bus nor the store.
 */
class DriftWatch {
public:
    struct Hooks {
        std::function<void(const DriftStatus&)> publish; // the Sensor's Drift* properties
        std::function<void(const std::string&)> advise;  // recalibration advised, once
        // A refined offset, saved as a new calibration (commitCalibration).
        std::function<void(const CalibrationRecord&, CalibrationCommitter::Completion)> commit;
    };

    // Both outlive the watch; `config` is the daemon's, reloads included.
    DriftWatch(const CalibrationState& calibration, const DaemonConfig& config, Hooks hooks);

    // The calibration in effect is now `status`: a new one (or a new g)
    // starts afresh; the bound is the configuration's.
    void follow(const CalibrationStatus& status);
    // The stream stopped (idle, lost): a rest in progress ends here.
    void endRest();
    void watch(std::span<const Reading> readings);
    void publish();

    const DriftEstimator& estimator() const { return drift_; }
    // The estimate over time against the calibration followed.
    const DriftTrail& trail() const { return trail_; }

private:
    void refineOffset();

    const CalibrationState& calibration_;
    const DaemonConfig& config_;
    Hooks hooks_;
    DriftEstimator drift_;
    DriftTrail trail_;
    std::optional<std::string> driftCalibration_; // the id it judges; nullopt: none
    bool refining_ = false;                       // a refined offset is being saved
};

} // namespace accel
