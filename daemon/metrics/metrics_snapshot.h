// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

/*
 * What accelcald tells a monitoring system about itself, at one moment: plain
 * values, collected by the service on its loop and formatted here
 * (metrics_text.h) without touching anything else.  Units are the ones the
 * metric names say: seconds, °C, m/s².
 */
namespace accel {

// One orientation the drift watch has seen the board rest in.
struct RestError {
    std::array<double, 3> direction{}; // unit vector, the calibrated frame
    double errorMps2 = 0;              // |a| - g of its typical rest, m/s^2
};

struct MetricsSnapshot {
    double nowSec = 0;                // Unix time of the snapshot
    double startTimeSec = 0;          // Unix time accelcald started
    std::optional<uint64_t> restarts; // starts since boot less this one (start_count.h)
    std::string state;                // Sensor.State: streaming, idle, no-device, error, ...

    bool calibrated = false;
    std::string calibrationId, calibrationMethod;
    std::optional<double> calibratedAtSec; // Unix time the calibration was made

    std::optional<double> temperatureC; // the die's, while known

    // The drift watch (empty optional: no rest seen yet).
    std::optional<double> driftRmsMps2;
    double driftBoundMps2 = 0;
    unsigned driftOrientations = 0;
    bool recalibrationAdvised = false;
    std::vector<RestError> rests;

    uint64_t clients = 0;
    uint64_t samplesPublished = 0; // readings sent to the socket since start
    uint64_t samplesDropped = 0;   // readings dropped for slow clients since start
};

} // namespace accel
