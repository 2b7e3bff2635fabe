// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <vector>

#include <gtest/gtest.h>

#include "session/calibration_committer.h"
#include "store/calibration_store.h"

namespace accel::test {

// A store whose writes complete when the test says so.
struct HeldCommitter : CalibrationCommitter {
    std::vector<CalibrationRecord> records;
    std::vector<Completion> pending;
    void commitCalibration(const CalibrationRecord& record, Completion done) override {
        records.push_back(record);
        pending.push_back(std::move(done));
    }
    void complete(Result<void> outcome) {
        ASSERT_FALSE(pending.empty());
        Completion done = std::move(pending.front());
        pending.erase(pending.begin());
        done(std::move(outcome));
    }
};

} // namespace accel::test
