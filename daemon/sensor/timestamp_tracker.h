// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>

namespace accel {

/*
 * Watches the driver's timestamps for lost and repeated samples.  The
 * inv_mpu6050 driver spreads its timestamps over the chip's period, so a
 * step of more than 1.5 periods means samples were lost on the way (chip
 * FIFO overflow, kernel buffer full) and a step that does not move forward
 * means a sample came twice or out of order.
 */
class TimestampTracker {
public:
    explicit TimestampTracker(int64_t periodNs = 0) : periodNs_(periodNs) {}

    void setPeriod(int64_t periodNs) { periodNs_ = periodNs; }
    // Forget the last timestamp (a new buffer session starts afresh).
    void restart() { havePrevious_ = false; }

    void observe(int64_t timestampNs);

    uint64_t gaps() const { return gaps_; }
    uint64_t lostSamples() const { return lostSamples_; }
    uint64_t backwardSteps() const { return backwardSteps_; }

private:
    int64_t periodNs_;
    int64_t previous_ = 0;
    bool havePrevious_ = false;
    uint64_t gaps_ = 0;
    uint64_t lostSamples_ = 0;
    uint64_t backwardSteps_ = 0;
};

} // namespace accel
