// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/iio_polled_source.h"

#include <cerrno>
#include <ctime>

#include <fmt/core.h>

#include "base/number_format.h"

namespace accel {

IioPolledSource::IioPolledSource(std::unique_ptr<IioDevice> device) : IioSource(std::move(device)) {
    SourceInfo& info = device_->info();
    info.buffered = false;
    info.trigger.clear();
    info.bufferSamples = 0;
}

IioPolledSource::~IioPolledSource() {
    stop();
}

Result<void> IioPolledSource::start(double rateHz) {
    stop();
    if (Result<void> r = prepare(rateHz); !r)
        return r;
    Result<UniqueFd> t = iio::makeTimer(periodNs_);
    if (!t)
        return std::unexpected(t.error());
    timer_ = std::move(*t);
    return {};
}

std::optional<std::array<int16_t, 3>> IioPolledSource::readGyro() {
    // A gyro value that cannot be read leaves this sample without the gyro
    // (counted), never the accelerometer without its sample.
    std::array<int16_t, 3> counts{};
    for (size_t i = 0; i < IioDevice::kGyroAxes.size(); ++i) {
        Result<std::string> text = device_->readAttr(device_->gyroAxis(i), "raw");
        std::optional<long long> v = text ? parseInteger(*text) : std::nullopt;
        if (!v || *v < INT16_MIN || *v > INT16_MAX) {
            ++stats_.readErrors;
            return std::nullopt;
        }
        counts[i] = int16_t(*v);
    }
    return counts;
}

void IioPolledSource::stop() {
    timer_.reset();
    temperatureReadNs_ = 0;
    temperatureC_ = std::numeric_limits<double>::quiet_NaN();
}

Result<size_t> IioPolledSource::read(std::span<Sample> out) {
    if (!timer_)
        return fail(-EBADFD, fmt::format("Device {} is not streaming", info().device));
    uint64_t ticks = iio::timerExpirations(timer_.get());
    if (ticks == 0 || out.empty())
        return 0;
    if (ticks > 1)
        stats_.overruns += ticks - 1; // the loop was late: those samples were never read
    Sample s;
    for (size_t i = 0; i < IioDevice::kAxes.size(); ++i) {
        Result<std::string> text = device_->readAttr(device_->axis(i), "raw");
        if (!text)
            return std::unexpected(
                failure(text.error().code, fmt::format("read in_{}_raw", IioDevice::kAxes[i])));
        std::optional<long long> v = parseInteger(*text);
        if (!v || *v < INT16_MIN || *v > INT16_MAX) {
            ++stats_.readErrors;
            return fail(-EINVAL, fmt::format("Device {}: invalid in_{}_raw '{}'", info().device,
                                             IioDevice::kAxes[i], *text));
        }
        s.counts[i] = int16_t(*v);
    }
    // Raw reads carry no driver timestamp; the driver's clock is realtime.
    s.timestampNs = iio::nowNs(CLOCK_REALTIME);
    if (device_->temperature()) {
        const int64_t now = iio::nowNs(CLOCK_MONOTONIC);
        if (temperatureReadNs_ == 0 || now - temperatureReadNs_ >= kTemperatureIntervalNs) {
            temperatureC_ = device_->readTemperatureC(); // NaN if it fails: not fatal
            temperatureReadNs_ = now;
        }
        s.temperatureC = temperatureC_;
    }
    if (device_->hasGyro())
        s.gyroCounts = readGyro();
    size_t count = 0;
    deliver(s, out, count);
    return count;
}

} // namespace accel
