// SPDX-License-Identifier: LGPL-2.1-or-later
#include "metrics/metrics_exporter.h"

#include <cerrno>
#include <cstring>
#include <ctime>

#include <fmt/core.h>

#include "base/guard_callback.h"
#include "base/log.h"
#include "metrics/metrics_file.h"
#include "metrics/metrics_text.h"
#include "metrics/start_count.h"

namespace accel {

namespace {

double realtimeSec() {
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    return double(now.tv_sec) + double(now.tv_nsec) / 1e9;
}

} // namespace

MetricsExporter::MetricsExporter(std::string directory, Collect collect, uint64_t intervalUs)
    : directory_(std::move(directory)), collect_(std::move(collect)), intervalUs_(intervalUs),
      startTimeSec_(realtimeSec()) {
}

Result<std::unique_ptr<MetricsExporter>>
MetricsExporter::create(sd_event* event, std::string directory, Collect collect,
                        uint64_t intervalUs, std::optional<std::string> startCountDirectory) {
    std::unique_ptr<MetricsExporter> exporter(
        new MetricsExporter(std::move(directory), std::move(collect), intervalUs));
    const std::string countIn =
        startCountDirectory ? *std::move(startCountDirectory) : runtimeDirectory();
    if (!countIn.empty()) {
        Result<StartCount> count = countStart(countIn);
        if (!count) {
            log::warning("Restarts not counted: {}", count.error().message);
        } else {
            if (!count->problem.empty())
                log::warning("{}", count->problem);
            exporter->restarts_ = count->starts - 1;
            log::info("Start {} since boot (counted in {}/{})", count->starts, countIn,
                      kStartCountFileName);
        }
    }
    sd_event_source* timer = nullptr;
    // The first write at once; a second's slack lets the loop batch wake-ups.
    int r = sd_event_add_time_relative(event, &timer, CLOCK_MONOTONIC, 0, 1'000'000,
                                       &MetricsExporter::onTimer, exporter.get());
    if (r < 0)
        return fail(r, fmt::format("Failed to add the metrics timer: {}", strerror(-r)));
    exporter->timer_.reset(timer);
    log::info("Metrics written to {}/{} every {} s", exporter->directory_, kMetricsFileName,
              double(intervalUs) / 1e6);
    return exporter;
}

MetricsExporter::~MetricsExporter() {
    timer_.reset();
    // Only a file this process wrote, and only through the same checks.
    if (written_)
        if (Result<void> removed = removeMetricsFile(directory_); !removed)
            log::warning("{}", removed.error().message);
}

Result<void> MetricsExporter::writeNow() {
    MetricsSnapshot snapshot = collect_();
    snapshot.nowSec = realtimeSec();
    snapshot.startTimeSec = startTimeSec_;
    snapshot.restarts = restarts_;
    Result<void> written = writeMetricsFile(directory_, formatMetrics(snapshot));
    if (!written) {
        if (written.error().message != lastError_)
            log::error("Metrics not written: {}; accelcald goes on without them and retries "
                       "every {} s",
                       written.error().message, double(intervalUs_) / 1e6);
        lastError_ = written.error().message;
        return written;
    }
    if (!lastError_.empty())
        log::notice("Metrics written to {} again", directory_);
    lastError_.clear();
    written_ = true;
    return written;
}

int MetricsExporter::onTimer(sd_event_source* source, uint64_t usec, void* userdata) noexcept {
    auto* self = static_cast<MetricsExporter*>(userdata);
    return guardCallback("metrics timer", [&] {
        (void)self->writeNow();
        sd_event_source_set_time(source, usec + self->intervalUs_);
        sd_event_source_set_enabled(source, SD_EVENT_ONESHOT);
        return 0;
    });
}

} // namespace accel
