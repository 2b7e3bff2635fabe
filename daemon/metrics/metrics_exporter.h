// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "metrics/metrics_snapshot.h"

namespace accel {

/*
 * Writes accelcald's metrics file (metrics_file.h) every few seconds from an
 * sd-event timer: a snapshot collected on the loop, formatted, written.
 * Never on the sample path; a write is a few kB to a local directory.
 *
 * A directory that cannot be used is logged once (again when the reason
 * changes, and when it works again) and retried at every tick: the daemon
 * serves on without metrics.  On destruction (a clean stop) the file is
 * removed, so that a stopped accelcald is absent from the dashboard rather
 * than frozen in its last state.
 */
class MetricsExporter {
public:
    using Collect = std::function<MetricsSnapshot()>;
    static constexpr uint64_t kDefaultIntervalUs = 5'000'000;

    // `startCountDirectory` is where this start is counted (start_count.h),
    // for accelcal_restarts_total: by default the runtime directory systemd
    // gives the service ($RUNTIME_DIRECTORY, /run/accelcal), "" for none.  A
    // directory that cannot be used is logged and the metric left out.
    static Result<std::unique_ptr<MetricsExporter>>
    create(sd_event* event, std::string directory, Collect collect,
           uint64_t intervalUs = kDefaultIntervalUs,
           std::optional<std::string> startCountDirectory = std::nullopt);
    ~MetricsExporter();

    // Collects and writes now (also what the timer does); the snapshot's
    // nowSec, startTimeSec (this exporter's creation) and restarts are set here.
    Result<void> writeNow();

private:
    MetricsExporter(std::string directory, Collect collect, uint64_t intervalUs);
    static int onTimer(sd_event_source* source, uint64_t usec, void* userdata) noexcept;

    std::string directory_;
    Collect collect_;
    uint64_t intervalUs_;
    double startTimeSec_;              // accelcald starts its exporter as it starts
    std::optional<uint64_t> restarts_; // since boot, when counted
    SdEventSourcePtr timer_;
    std::string lastError_; // logged already; empty: the last write worked
    bool written_ = false;  // a file of ours is there to remove
};

} // namespace accel
