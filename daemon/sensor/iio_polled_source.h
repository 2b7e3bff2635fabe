// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>

#include "base/unique_fd.h"
#include "sensor/iio_device.h"

namespace accel {

/*
 * A device without a buffer: the raw attributes, read once per tick of a
 * timerfd at the driver's rate.  fd() is that timerfd.  Raw reads carry no
 * driver timestamp, so samples are stamped on the driver's clock (realtime)
 * as they are read.  in_temp_raw is read in the same tick, at most once per
 * kTemperatureIntervalNs (a die warms over minutes; every read of a chip
 * attribute costs an i2c transfer), and the samples in between carry it.
 * With a gyro, in_anglvel_{x,y,z}_raw are read in every tick as the accel.
 */
class IioPolledSource final : public IioSource {
public:
    explicit IioPolledSource(std::unique_ptr<IioDevice> device);
    ~IioPolledSource() override;

    Result<void> start(double rateHz) override;
    void stop() override;
    int fd() const override { return timer_.get(); }
    Result<size_t> read(std::span<Sample> out) override;

    static constexpr int64_t kTemperatureIntervalNs = 1'000'000'000;

private:
    std::optional<std::array<int16_t, 3>> readGyro();

    UniqueFd timer_;
    int64_t temperatureReadNs_ = 0; // CLOCK_MONOTONIC of the last in_temp_raw read
    double temperatureC_ = std::numeric_limits<double>::quiet_NaN();
};

} // namespace accel
