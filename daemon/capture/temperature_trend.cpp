// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/temperature_trend.h"

#include <cmath>

namespace accel {

void TemperatureTrend::add(int64_t timeNs, double celsius) {
    if (!std::isfinite(celsius))
        return;
    if (size_ > 0) {
        const Point& last = at(size_ - 1);
        if (timeNs < last.timeNs)
            reset();
        else if (timeNs - last.timeNs < kPointIntervalNs) {
            // Within one interval: the newest value stands for it.
            points_[(head_ + size_ - 1) % kCapacity].celsius = celsius;
            return;
        }
    }
    dropOlderThan(timeNs - kWindowNs);
    if (size_ == kCapacity) {
        head_ = (head_ + 1) % kCapacity;
        --size_;
    }
    points_[(head_ + size_) % kCapacity] = Point{timeNs, celsius};
    ++size_;
}

void TemperatureTrend::dropOlderThan(int64_t timeNs) {
    while (size_ > 0 && at(0).timeNs < timeNs) {
        head_ = (head_ + 1) % kCapacity;
        --size_;
    }
}

std::optional<double> TemperatureTrend::latest() const {
    if (size_ == 0)
        return std::nullopt;
    return at(size_ - 1).celsius;
}

std::optional<double> TemperatureTrend::ratePerMinute() const {
    if (size_ < 3 || at(size_ - 1).timeNs - at(0).timeNs < kMinSpanNs)
        return std::nullopt;
    // Centred on the first point: seconds and degC stay small numbers.
    const int64_t t0 = at(0).timeNs;
    const double c0 = at(0).celsius;
    double st = 0, sc = 0, stt = 0, stc = 0;
    for (size_t i = 0; i < size_; ++i) {
        const double t = double(at(i).timeNs - t0) * 1e-9;
        const double c = at(i).celsius - c0;
        st += t;
        sc += c;
        stt += t * t;
        stc += t * c;
    }
    const double n = double(size_);
    const double denominator = n * stt - st * st;
    if (!(denominator > 0))
        return std::nullopt;
    return (n * stc - st * sc) / denominator * 60.0;
}

bool TemperatureTrend::changing() const {
    const std::optional<double> rate = ratePerMinute();
    return rate && std::fabs(*rate) > kWarmingCPerMinute;
}

} // namespace accel
