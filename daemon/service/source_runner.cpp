// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/source_runner.h"

#include <algorithm>
#include <cstring>

#include <sys/epoll.h>

#include "base/guard_callback.h"
#include "base/log.h"

namespace accel {

namespace {

constexpr size_t kBatch = 256;
// Reads per wake-up before yielding to the rest of the loop (the bus, the
// socket): at 1 kHz a wake-up rarely needs more than one.
constexpr int kMaxReadsPerWakeup = 8;

} // namespace

SourceRunner::SourceRunner(sd_event* event, Opener opener, double rateHz, Callbacks callbacks)
    : event_(event), opener_(std::move(opener)), rateHz_(rateHz), callbacks_(std::move(callbacks)),
      buffer_(kBatch) {
}

SourceRunner::~SourceRunner() {
    io_.reset();
    retry_.reset();
    grow_.reset();
    if (source_)
        source_->stop();
}

void SourceRunner::start() {
    if (!source_)
        tryOpen();
}

void SourceRunner::suspend() {
    io_.reset();
    retry_.reset();
    grow_.reset();
    appliedLatency_ = wantedLatency_;
    if (source_) {
        source_->stop(); // disables the kernel buffer: the driver may suspend the chip
        source_.reset();
    }
    retryUs_ = kMinRetryUs;
    failures_ = 0;
}

void SourceRunner::restart(double rateHz) {
    rateHz_ = rateHz;
    if (source_)
        close("reopening it with new settings", false);
    retry_.reset();
    retryUs_ = kMinRetryUs;
    tryOpen();
}

void SourceRunner::setRefillLatency(std::chrono::nanoseconds latency) {
    wantedLatency_ = latency;
    // 0 (the source's default) is the longest.
    const auto longer = [](std::chrono::nanoseconds a, std::chrono::nanoseconds b) {
        return b.count() != 0 && (a.count() == 0 || a > b);
    };
    if (latency == appliedLatency_) {
        grow_.reset();
        return;
    }
    if (!longer(latency, appliedLatency_)) {
        grow_.reset();
        applyLatency(latency);
        return;
    }
    if (grow_ || !source_) {
        if (!source_)
            appliedLatency_ = latency; // applied at the next open
        return;
    }
    sd_event_source* timer = nullptr;
    int r = sd_event_add_time_relative(event_, &timer, CLOCK_MONOTONIC, kGrowDelayUs, 100'000,
                                       &SourceRunner::onGrow, this);
    if (r < 0) {
        log::warning("Failed to schedule the sensor's refill change: {}", strerror(-r));
        applyLatency(latency);
        return;
    }
    grow_.reset(timer);
}

void SourceRunner::applyLatency(std::chrono::nanoseconds latency) {
    appliedLatency_ = latency;
    if (!source_)
        return;
    if (Result<void> r = source_->setRefillLatency(latency); !r)
        close(r.error().message, true);
}

int SourceRunner::onGrow(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<SourceRunner*>(userdata);
    return guardCallback("sensor refill change", [&] {
        self->grow_.reset();
        self->applyLatency(self->wantedLatency_);
        return 0;
    });
}

void SourceRunner::tryOpen() {
    retry_.reset();
    auto fail = [this](const Error& error) {
        // The first failure is worth a warning; the retries are not.
        if (failures_++ == 0 || error.message != lastError_)
            log::warning("{}; retrying", error.message);
        else
            log::debug("{}; retrying in {} ms", error.message, retryUs_ / 1000);
        lastError_ = error.message;
        scheduleRetry();
        if (callbacks_.openFailed)
            callbacks_.openFailed(error);
    };

    Result<std::unique_ptr<SampleSource>> opened = opener_();
    if (!opened)
        return fail(opened.error());
    std::unique_ptr<SampleSource> source = std::move(*opened);
    // The latency wanted now, with no delay: nothing streams yet.
    grow_.reset();
    appliedLatency_ = wantedLatency_;
    if (Result<void> set = source->setRefillLatency(appliedLatency_); !set)
        return fail(set.error());
    if (Result<void> started = source->start(rateHz_); !started)
        return fail(started.error());

    sd_event_source* io = nullptr;
    int r = sd_event_add_io(event_, &io, source->fd(), EPOLLIN, &SourceRunner::onReadable, this);
    if (r < 0) {
        source->stop();
        return fail(Error{r, std::string("Failed to watch the sensor: ") + strerror(-r)});
    }
    io_.reset(io);
    // A refill goes before the clients' and the bus's events that are
    // pending in the same loop iteration (sd-event dispatches one source
    // per iteration, by priority): it is what a low-latency client waits
    // for.
    sd_event_source_set_priority(io, SD_EVENT_PRIORITY_IMPORTANT);
    source_ = std::move(source);
    failures_ = 0;
    retryUs_ = kMinRetryUs;
    lastError_.clear();
    const SourceInfo& info = source_->info();
    rateSeen_ = info.rateHz;
    log::info("Streaming {} ({}) at {} Hz, {}", info.device, info.uri, info.rateHz,
              info.buffered ? "buffered" : "polled");
    if (callbacks_.opened)
        callbacks_.opened(info);
}

int SourceRunner::onReadable(sd_event_source*, int, uint32_t revents, void* userdata) noexcept {
    auto* self = static_cast<SourceRunner*>(userdata);
    return guardCallback("sensor data", [&] {
        self->readAvailable(revents);
        return 0;
    });
}

void SourceRunner::readAvailable(uint32_t revents) {
    size_t total = 0;
    for (int i = 0; i < kMaxReadsPerWakeup && source_; ++i) {
        Result<size_t> n = source_->read(buffer_);
        if (!n) {
            close(n.error().message, true);
            return;
        }
        total += *n;
        if (*n > 0 && callbacks_.samples)
            callbacks_.samples(std::span<const Sample>(buffer_.data(), *n));
        if (*n < buffer_.size())
            break;
    }
    // Readable with nothing to read and the other end gone: the device
    // went away.  Waiting for the next wake-up would spin.
    if (source_ && total == 0 && (revents & (EPOLLHUP | EPOLLERR))) {
        close("Failed to read the sensor: the device hung up", true);
        return;
    }
    if (source_ && source_->info().rateHz != rateSeen_) {
        rateSeen_ = source_->info().rateHz;
        if (callbacks_.changed)
            callbacks_.changed(source_->info());
    }
}

void SourceRunner::close(const std::string& reason, bool retry) {
    io_.reset();
    if (source_) {
        source_->stop();
        source_.reset();
    }
    lastError_ = reason;
    if (retry)
        log::warning("Sensor lost: {}", reason);
    if (callbacks_.lost)
        callbacks_.lost(reason, retry);
    if (retry)
        scheduleRetry();
}

void SourceRunner::scheduleRetry() {
    if (retry_)
        return;
    uint64_t now = 0;
    sd_event_now(event_, CLOCK_MONOTONIC, &now);
    sd_event_source* timer = nullptr;
    int r = sd_event_add_time(event_, &timer, CLOCK_MONOTONIC, now + retryUs_, 10'000,
                              &SourceRunner::onRetry, this);
    if (r < 0) {
        log::error("Failed to schedule a sensor retry: {}", strerror(-r));
        return;
    }
    retry_.reset(timer);
    retryUs_ = std::min(retryUs_ * 2, kMaxRetryUs);
}

int SourceRunner::onRetry(sd_event_source*, uint64_t, void* userdata) noexcept {
    auto* self = static_cast<SourceRunner*>(userdata);
    return guardCallback("sensor retry", [&] {
        // The timer fired once; release it before trying (tryOpen may
        // schedule the next one).
        self->retry_.reset();
        self->tryOpen();
        return 0;
    });
}

} // namespace accel
