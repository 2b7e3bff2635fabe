// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>

namespace accel {

// The readings that sums over a run hold (a detector's window, a rest): how
// many, and when the first and the last were taken.  Both estimators' sums
// are one (DriftEstimator's, GyroBiasEstimator's).
struct ReadingSpan {
    double count = 0;
    int64_t firstNs = 0, lastNs = 0;

    // One more reading, taken at `timestampNs`.
    void note(int64_t timestampNs) {
        if (count == 0)
            firstNs = timestampNs;
        lastNs = timestampNs;
        ++count;
    }
};

// Appends the later run `later` to `run` (sums of one kind, each a
// ReadingSpan): an empty `later` changes nothing and an empty `run` becomes
// `later`; otherwise `addSums(run, later)` adds what they hold beyond the
// span, and the span reaches on to later's last reading.
template <typename Sums, typename AddSums>
void appendRun(Sums& run, const Sums& later, AddSums addSums) {
    if (later.count == 0)
        return;
    if (run.count == 0) {
        run = later;
        return;
    }
    addSums(run, later);
    run.count += later.count;
    run.lastNs = later.lastNs;
}

} // namespace accel
