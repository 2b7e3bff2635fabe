// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "capture/still_detector.h"
#include "commands/thermal_recording.h"
#include "fit/model.h"

namespace accel::cli {

/*
 * Turns the readings of a thermal recording into interval means of still
 * readings.  Stillness is the project's one still detector's (StillDetector,
 * the wizard's and screening's): only windows it finds quiet and part of a
 * still run are averaged; a window that is not (a hand, a bump, a slide)
 * throws the interval in progress away, so that no mean mixes a rest with
 * motion.  A still run that restarts because the mean crept by more than
 * its maxDrift (tens of degC of drift do that) is still a rest: its windows
 * count.  Memory: the readings of one detector window.
 *
 * With the gyro (its uncorrected output, rad/s), a window counts only when
 * the gyro is quiet too, as for the daemon's rests (drift/gyro_bias_
 * estimator.h): each axis's spread at most kMaxGyroSpread and its mean
 * within kMaxGyroStep of the last quiet window's (kept through motion); a
 * turn the accelerometer cannot see (about the vertical) is motion.  The interval then carries the
 * gyro's mean beside V's.
 */
class ThermalAverager {
public:
    enum class Event {
        None,
        Interval, // interval() holds a completed interval
        Motion,   // the board moved: the interval in progress is discarded
    };

    explicit ThermalAverager(double intervalSeconds, const StillOptions& still = {});

    // 0.57 deg/s of spread in a window, 0.29 deg/s from one window to the
    // next: the daemon's rests' thresholds.
    static constexpr double kMaxGyroSpread = 0.01; // rad/s
    static constexpr double kMaxGyroStep = 0.005;  // rad/s

    // One reading: V (uncorrected, m/s^2), the die temperature and the
    // gyro's uncorrected output (rad/s; none on a board without a gyro), at
    // its timestamp (ns, any clock that does not go backwards).
    Event add(int64_t timestampNs, const Vec3& v, double temperatureC,
              const std::optional<Vec3>& gyro = std::nullopt);

    const ThermalInterval& interval() const { return interval_; }
    // Intervals in progress thrown away because of motion.
    uint64_t discarded() const { return discarded_; }
    // Readings no sensor gives (pose_samples.h: not numbers, beyond 16 g),
    // dropped before the still detector sees them.
    uint64_t droppedReadings() const { return droppedReadings_; }

private:
    struct Pending {
        int64_t timestampNs;
        Vec3 v;
        double temperatureC;
        std::optional<Vec3> gyro;
    };

    // The closed window's gyro is quiet (or there is none).
    bool quietGyro(uint64_t closedEnd);

    int64_t intervalNs_;
    StillDetector detector_;
    std::deque<Pending> window_; // readings from detector reading first_ on
    uint64_t first_ = 0;
    Vec3 sum_ = Vec3::Zero();
    Vec3 sumGyro_ = Vec3::Zero();
    double sumC_ = 0;
    uint64_t count_ = 0;
    uint64_t gyroCount_ = 0;
    std::optional<Vec3> lastGyroMean_; // the last quiet window's
    int64_t firstNs_ = 0, lastNs_ = 0;
    bool moving_ = false;
    uint64_t discarded_ = 0;
    uint64_t droppedReadings_ = 0;
    ThermalInterval interval_;
};

} // namespace accel::cli
