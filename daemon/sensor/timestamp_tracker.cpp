// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/timestamp_tracker.h"

namespace accel {

void TimestampTracker::observe(int64_t timestampNs) {
    if (havePrevious_ && periodNs_ > 0) {
        int64_t step = timestampNs - previous_;
        if (step <= 0) {
            ++backwardSteps_;
        } else if (2 * step > 3 * periodNs_) {
            ++gaps_;
            // Round to the nearest whole number of periods.
            lostSamples_ += static_cast<uint64_t>((step + periodNs_ / 2) / periodNs_ - 1);
        }
    }
    previous_ = timestampNs;
    havePrevious_ = true;
}

} // namespace accel
