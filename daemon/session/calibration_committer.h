// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>

#include "base/result.h"
#include "store/calibration_store.h"

namespace accel {

/*
 * Where a session's accepted calibration goes: the daemon stores and applies
 * it.  The seam lets the session be tested without a store or a loop.
 */
class CalibrationCommitter {
public:
    virtual ~CalibrationCommitter() = default;

    // Runs on the event loop once a change is stored (or failed).
    using Completion = std::function<void(Result<void>)>;

    /*
     * Stores `record` atomically and applies it at once.  The write (with
     * its fsyncs) may run off the event loop; `done` runs on the loop after
     * it, exactly once, unless the committer is destroyed first.  On failure
     * the previous calibration stays stored and active.
     */
    virtual void commitCalibration(const CalibrationRecord& record, Completion done) = 0;
};

} // namespace accel
