// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "base/unique_fd.h"
#include "sensor/iio_device.h"

namespace accel {

/*
 * A device without a buffer: the raw attributes, read once per tick of a
 * timerfd at the driver's rate.  fd() is that timerfd.  Raw reads carry no
 * driver timestamp, so samples are stamped on the driver's clock (realtime)
 * as they are read.
 */
class IioPolledSource final : public IioSource {
public:
    explicit IioPolledSource(std::unique_ptr<IioDevice> device);
    ~IioPolledSource() override;

    Result<void> start(double rateHz) override;
    void stop() override;
    int fd() const override { return timer_.get(); }
    Result<size_t> read(std::span<Sample> out) override;

private:
    UniqueFd timer_;
};

} // namespace accel
