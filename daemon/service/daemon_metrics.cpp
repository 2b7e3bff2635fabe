// SPDX-License-Identifier: LGPL-2.1-or-later
// The daemon's state as metrics (daemon/metrics): what a dashboard of many
// boards asks of each one.  Collected on the loop by the metrics timer.
#include "fit/gravity.h"
#include "service/daemon.h"

namespace accel {

MetricsSnapshot Daemon::metricsSnapshot() const {
    MetricsSnapshot s;
    s.state = deviceStateName(state_);
    if (const std::optional<CalibrationRecord>& active = calibration_.active()) {
        s.calibrated = true;
        s.calibrationId = active->id;
        s.calibrationMethod = active->method;
        if (active->createdAtUs > 0)
            s.calibratedAtSec = double(active->createdAtUs) / 1e6;
    }
    if (latest_ && state_ == DeviceState::Streaming)
        s.temperatureC = latest_->temperatureC; // NaN (left out) without a temperature channel
    // The drift watch works in mg of standard gravity (fit/gravity.h).
    const DriftEstimator& watch = drift_.estimator();
    const DriftEstimate& drift = watch.estimate();
    if (drift.known())
        s.driftRmsMps2 = drift.rmsMg * kMilliG;
    s.driftBoundMps2 = watch.options().boundMg * kMilliG;
    s.driftOrientations = drift.orientations;
    s.recalibrationAdvised = watch.advised();
    for (const DriftCluster& cluster : watch.clusters())
        if (cluster.used && cluster.kept > 0)
            s.rests.push_back({cluster.direction, cluster.typical().errorMg * kMilliG});
    if (stream_) {
        const StreamStats stats = stream_->stats();
        s.clients = stream_->clientCount();
        s.samplesPublished = stats.published;
        s.samplesDropped = stats.dropped;
    }
    return s;
}

} // namespace accel
