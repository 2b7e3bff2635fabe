// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "sensor/sample_source.h"

namespace accel {

/*
 * The sample source's lifecycle on the event loop: open, stream (the
 * source's fd wakes the loop; no thread, no polling), and when the device
 * goes away or fails, close it and reopen with a bounded exponential
 * backoff until it is back.  Never a busy loop: a source that reports
 * readable but yields nothing with a hang-up is treated as gone.
 */
class SourceRunner {
public:
    using Opener = std::function<Result<std::unique_ptr<SampleSource>>()>;
    struct Callbacks {
        std::function<void(const SourceInfo&)> opened;
        // The source closed: `unexpected` when the device went away or
        // failed (a retry follows), not when restart() closed it on purpose.
        std::function<void(const std::string& reason, bool unexpected)> lost;
        std::function<void(std::span<const Sample>)> samples;
        // Opening failed (and a retry is scheduled).
        std::function<void(const Error& error)> openFailed;
        // What the open source says about itself changed (the rate it
        // measured differs from the one the driver reported).
        std::function<void(const SourceInfo&)> changed;
    };

    // Backoff between reopen attempts.
    static constexpr uint64_t kMinRetryUs = 250'000;
    static constexpr uint64_t kMaxRetryUs = 5'000'000;

    SourceRunner(sd_event* event, Opener opener, double rateHz, Callbacks callbacks);
    ~SourceRunner();
    SourceRunner(const SourceRunner&) = delete;
    SourceRunner& operator=(const SourceRunner&) = delete;

    // Tries to open now; on failure a retry is scheduled.
    void start();
    // Closes the source and stops retrying, without the lost callback:
    // nobody needs the sensor (the daemon is idle).  start() resumes.
    void suspend();
    // Closes the source and opens it again (a new rate, a reload).
    void restart(double rateHz);
    // The rate of the next open, without opening (while suspended).
    void setRate(double rateHz) { rateHz_ = rateHz; }
    // The longest a sample may wait in the source (SampleSource::
    // setRefillLatency; 0: its default).  A shorter one applies at once (a
    // client asked for it); a longer one only once it has been wanted for
    // kGrowDelayUs, so that clients coming and going do not make the
    // buffer be re-created at every connection.
    void setRefillLatency(std::chrono::nanoseconds latency);
    std::chrono::nanoseconds refillLatency() const { return appliedLatency_; }
    static constexpr uint64_t kGrowDelayUs = 2'000'000;

    bool streaming() const { return source_ != nullptr; }
    const SourceInfo* info() const { return source_ ? &source_->info() : nullptr; }
    const std::string& lastError() const { return lastError_; }

private:
    static int onReadable(sd_event_source* s, int fd, uint32_t revents, void* userdata) noexcept;
    static int onRetry(sd_event_source* s, uint64_t usec, void* userdata) noexcept;
    static int onGrow(sd_event_source* s, uint64_t usec, void* userdata) noexcept;
    void applyLatency(std::chrono::nanoseconds latency);

    void tryOpen();
    void readAvailable(uint32_t revents);
    void close(const std::string& reason, bool retry);
    void scheduleRetry();

    sd_event* event_;
    Opener opener_;
    double rateHz_;
    Callbacks callbacks_;
    std::unique_ptr<SampleSource> source_;
    SdEventSourcePtr io_;
    SdEventSourcePtr retry_;
    SdEventSourcePtr grow_;
    std::chrono::nanoseconds wantedLatency_{0};
    std::chrono::nanoseconds appliedLatency_{0};
    uint64_t retryUs_ = kMinRetryUs;
    unsigned failures_ = 0;
    double rateSeen_ = 0; // the source's info().rateHz last passed on
    std::string lastError_;
    std::vector<Sample> buffer_;
};

} // namespace accel
