// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bus/calibrator_controller.h"

namespace accel {

/*
 * The drift watch's estimate over time (Sensor.DriftHistory, the report's
 * drift plot): a point each time the estimate takes a new value, in memory
 * only, since the calibration in use was taken (a new one starts afresh, as
 * the watch does).  Bounded whatever the uptime: at kMaxPoints every other
 * point is dropped, so the trail keeps covering the whole time at half the
 * resolution, its first point and its newest always kept.
 */
class DriftTrail {
public:
    static constexpr size_t kMaxPoints = 256;

    // The estimate at `atUs` (µs since the epoch); a NaN (not known yet) or
    // an unchanged value adds nothing.
    void record(uint64_t atUs, double rmsMg);
    void clear() { points_.clear(); }
    const std::vector<DriftPoint>& points() const { return points_; }

private:
    std::vector<DriftPoint> points_;
};

} // namespace accel
