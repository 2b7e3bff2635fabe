// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "bus/calibrator_controller.h"
#include "drift/gyro_bias_estimator.h"
#include "fit/model.h"
#include "sensor/reading.h"
#include "service/calibration_state.h"
#include "store/daemon_config.h"

namespace accel {

/*
 * The gyro's bias in use (issue 24, item 3): the estimate from the board's
 * natural rests (drift/gyro_bias_estimator.h) and the policy of which bias
 * the daemon subtracts.  ArduPilot and PX4 measure the gyro's bias at every
 * boot and use it; here the estimate is subtracted once minRests rests agree
 * on it (refine-gyro-bias, on by default), the calibration's [gyro] bias
 * until then (or none), and it is never written to the store: a calibration
 * changes only when the user saves one.  Once settled, the last settled
 * estimate stays in use while later rests disagree (a warming die), until
 * they agree again.  What it shows goes out through `publish` (the Sensor's
 * GyroBias* properties), so this class knows neither the bus nor the store.
 */
class GyroBiasWatch {
public:
    using Publish = std::function<void(const GyroBiasStatus&)>;

    // Both outlive the watch; `config` is the daemon's, reloads included.
    GyroBiasWatch(const CalibrationState& calibration, const DaemonConfig& config, Publish publish);

    // The bias to subtract from the gyro now (rad/s), or null: none.
    const Vec3* bias() const;
    /*
     * The gyro's b(T) in effect (the calibration's [gyro-thermal]), or
     * null, and the temperature bias() is at, Tb: the calibration's (its
     * [gyro] bias was measured there, and the rests' estimate is referred
     * there through the model); NaN: the model's own reference.
     */
    const ThermalDrift* thermal() const;
    double biasTemperatureC() const;
    // The calibration or the configuration changed: what applies may too.
    void follow();
    // The stream stopped (idle, lost): a rest in progress ends here.
    void endRest();
    // A batch, corrected with `applied` (what bias() was for it) and then
    // `appliedAxes` (the calibration's T K, undone here: the rests are of the
    // chip's own output, and the estimate replaces b under T K).
    void watch(std::span<const Reading> readings, const Vec3* applied,
               const std::optional<Mat3>& appliedAxes = std::nullopt);
    void publish();

    const GyroBiasEstimator& estimator() const { return estimator_; }

private:
    const CalibrationState& calibration_;
    const DaemonConfig& config_;
    Publish publish_;
    // Refers the estimator's rests through the model in effect now.
    void followThermal();

    GyroBiasEstimator estimator_;
    std::optional<Vec3> settled_;     // the last settled estimate
    std::vector<Reading> inChipAxes_; // watch()'s batch without T K
};

} // namespace accel
