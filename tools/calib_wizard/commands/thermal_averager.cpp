// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/thermal_averager.h"

#include <cmath>

#include "capture/pose_samples.h"

namespace accel::cli {

ThermalAverager::ThermalAverager(double intervalSeconds, const StillOptions& still)
    : intervalNs_(static_cast<int64_t>(std::llround(intervalSeconds * 1e9))), detector_(still) {
}

bool ThermalAverager::quietGyro(uint64_t closedEnd) {
    Vec3 sum = Vec3::Zero(), squares = Vec3::Zero();
    double n = 0;
    std::optional<Vec3> origin;
    for (uint64_t i = first_; i < closedEnd && i - first_ < window_.size(); ++i) {
        const Pending& p = window_[static_cast<size_t>(i - first_)];
        if (!p.gyro)
            return true; // no gyro: the accelerometer's verdict alone
        if (!origin)
            origin = *p.gyro;
        const Vec3 d = *p.gyro - *origin; // about the first: the spread is tiny
        sum += d;
        squares += d.cwiseProduct(d);
        ++n;
    }
    if (n < 2)
        return true;
    const Vec3 mean = *origin + sum / n;
    const Vec3 variance = (squares - sum.cwiseProduct(sum) / n) / (n - 1);
    const bool quiet =
        variance.maxCoeff() <= kMaxGyroSpread * kMaxGyroSpread &&
        (!lastGyroMean_ || (mean - *lastGyroMean_).cwiseAbs().maxCoeff() <= kMaxGyroStep);
    // Against the last quiet window, kept through motion: a steady turn
    // that follows a move is no rest, and the board is back once the gyro
    // reads what it read before.  Slow drift moves it window by window.
    if (quiet)
        lastGyroMean_ = mean;
    return quiet;
}

ThermalAverager::Event ThermalAverager::add(int64_t timestampNs, const Vec3& v, double temperatureC,
                                            const std::optional<Vec3>& gyro) {
    // The rule of every pose (pose_samples.h): a corrupted reading is not
    // motion, and must not end the interval in progress.
    if (!sampleInRange({v[0], v[1], v[2]}, SampleUnits{CaptureUnits::MetresPerSecond2, 0, 1.0}) ||
        !std::isfinite(temperatureC) || (gyro && !gyro->allFinite())) {
        ++droppedReadings_;
        return Event::None;
    }
    window_.push_back({timestampNs, v, temperatureC, gyro});
    const auto verdict = detector_.add(timestampNs, {v[0], v[1], v[2]});
    if (verdict == StillDetector::Verdict::Pending)
        return Event::None;

    // The reading just added begins the next window: the closed one is
    // everything before detector_.windowBegin().
    const uint64_t closedEnd = detector_.windowBegin();
    const bool quiet = detector_.still() && detector_.runEnd() == closedEnd && quietGyro(closedEnd);
    Event event = Event::None;
    if (quiet) {
        moving_ = false;
        for (uint64_t i = first_; i < closedEnd && !window_.empty(); ++i) {
            const Pending& p = window_[static_cast<size_t>(i - first_)];
            if (count_ == 0)
                firstNs_ = p.timestampNs;
            lastNs_ = p.timestampNs;
            sum_ += p.v;
            sumC_ += p.temperatureC;
            ++count_;
            if (p.gyro) {
                sumGyro_ += *p.gyro;
                ++gyroCount_;
            }
        }
        if (count_ > 1 && lastNs_ - firstNs_ >= intervalNs_) {
            const double n = static_cast<double>(count_);
            interval_.timeUs = static_cast<uint64_t>(std::max<int64_t>(0, lastNs_ / 1000));
            interval_.temperatureC = sumC_ / n;
            interval_.v = sum_ / n;
            interval_.count = count_;
            // The gyro's mean only over the very same readings.
            interval_.gyro =
                gyroCount_ == count_ ? std::optional<Vec3>(sumGyro_ / n) : std::nullopt;
            sum_ = Vec3::Zero();
            sumGyro_ = Vec3::Zero();
            sumC_ = 0;
            count_ = 0;
            gyroCount_ = 0;
            event = Event::Interval;
        }
    } else {
        if (count_ > 0)
            ++discarded_;
        sum_ = Vec3::Zero();
        sumGyro_ = Vec3::Zero();
        sumC_ = 0;
        count_ = 0;
        gyroCount_ = 0;
        if (!moving_)
            event = Event::Motion;
        moving_ = true;
    }
    while (first_ < closedEnd && !window_.empty()) {
        window_.pop_front();
        ++first_;
    }
    return event;
}

} // namespace accel::cli
