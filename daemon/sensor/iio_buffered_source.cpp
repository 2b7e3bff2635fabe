// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/iio_buffered_source.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <ctime>

#include <fmt/core.h>
#include <iio.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>

#include "base/log.h"
#include "sensor/iio_text.h"
#include "sensor/scan_element.h"

namespace accel {

using iio::errnoText;
using iio::nowNs;

namespace {

// Half the shortest silence that counts as a stalled device: one wake-up a
// second while the data flows (each tick is a wake-up the clients did not
// ask for).  A device that went away is noticed at the first tick after its
// last samples (checkSilence), a stalled one 2 to 3 s after them.
constexpr int64_t kWatchdogIntervalNs = IioBufferedSource::kMinSilenceNs / 2;

// A scan element's encoding, if it decodes into what the code stores (a
// signed integer of at most `maxBits`, one per record); its offset is set
// once the buffer exists.
Result<ScanElement> scanElementOf(const iio_channel* chn, const char* name, unsigned maxBits) {
    const iio_data_format* f = iio_channel_get_data_format(chn);
    std::optional<ScanElement> e;
    if (f->bits <= maxBits && f->is_signed && f->repeat <= 1)
        e = ScanElement::fromFormat(f->length, f->bits, f->shift, f->is_be, f->is_signed);
    if (!e)
        return fail(-ENOTSUP, fmt::format("Unsupported scan format for {}: {}e:{}{}/{}>>{}", name,
                                          f->is_be ? 'b' : 'l', f->is_signed ? 's' : 'u', f->bits,
                                          f->length, f->shift));
    return *e;
}

// The element of `chn` in the records of `buffer`: its encoding and where it
// sits (libiio's own layout, never a hard-coded one).
Result<ScanElement> placeScanElement(iio_buffer* buffer, const iio_channel* chn, const char* name,
                                     unsigned maxBits) {
    Result<ScanElement> e = scanElementOf(chn, name, maxBits);
    if (e)
        e->setOffset(static_cast<const uint8_t*>(iio_buffer_first(buffer, chn)) -
                     static_cast<const uint8_t*>(iio_buffer_start(buffer)));
    return e;
}

int16_t toCount(int64_t v) {
    return static_cast<int16_t>(std::clamp<int64_t>(v, INT16_MIN, INT16_MAX));
}

} // namespace

void IioBufferedSource::BufferDeleter::operator()(iio_buffer* buffer) const {
    iio_buffer_destroy(buffer); // disables the kernel buffer
}

IioBufferedSource::IioBufferedSource(std::unique_ptr<IioDevice> device)
    : IioSource(std::move(device)) {
    device_->info().buffered = true;
}

IioBufferedSource::~IioBufferedSource() {
    stop();
}

size_t IioBufferedSource::samplesPerRefill(double rateHz) {
    return std::max<size_t>(1, size_t(std::lround(rateHz / 25)));
}

size_t IioBufferedSource::samplesForLatency(std::chrono::nanoseconds latency, int64_t periodNs) {
    if (latency.count() <= 0 || periodNs <= 0)
        return 1;
    // The socket grants whole periods at the rate it knows; here the period
    // is rounded to the nanosecond (1e9 / 333 Hz), so a grant of n periods
    // may come out a few ns short of n of ours: a thousandth of a period of
    // slack keeps it n (2 ms at 1 kHz: 2, not 1) and a latency between two
    // whole numbers still rounds down, as setRefillLatency promises.
    return size_t(
        std::clamp<int64_t>((latency.count() + periodNs / 1000) / periodNs, 1, 1'000'000));
}

size_t IioBufferedSource::refillSamples() const {
    return refillLatency_.count() > 0 ? samplesForLatency(refillLatency_, periodNs_)
                                      : samplesPerRefill(info().rateHz);
}

Result<void> IioBufferedSource::start(double rateHz) {
    stop();
    // The full-scale range may have changed since open (it is writable).
    if (Result<void> r = prepare(rateHz); !r)
        return r;

    epoll_.reset(epoll_create1(EPOLL_CLOEXEC));
    pendingEvent_.reset(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!epoll_ || !pendingEvent_) {
        int err = errno;
        stop();
        return fail(-err, "Failed to create the sensor's event fds: " + errnoText(err));
    }
    Result<void> started = selectTrigger();
    if (started)
        started = createBuffer();
    if (started)
        started = watch(pendingEvent_.get());
    if (!started) {
        stop();
        return started;
    }
    lastSampleMonoNs_ = nowNs(CLOCK_MONOTONIC);
    reportedRateHz_ = info().rateHz;
    return {};
}

Result<void> IioBufferedSource::watch(int fd) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = fd;
    if (epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) < 0)
        return fail(-errno, "Failed to watch a sensor fd: " + errnoText(errno));
    return {};
}

Result<void> IioBufferedSource::selectTrigger() {
    SourceInfo& info = device_->info();
    for (size_t i = 0; i < IioDevice::kAxes.size(); ++i)
        if (Result<ScanElement> r = scanElementOf(device_->axis(i), IioDevice::kAxes[i], 16); !r)
            return std::unexpected(r.error());
    if (iio_channel* ts = device_->timestamp())
        if (Result<ScanElement> r = scanElementOf(ts, "timestamp", 64); !r)
            return std::unexpected(r.error());

    // The driver's trigger is its default; set it only if someone changed it.
    const iio_device* dev = device_->device();
    const iio_device* trigger = nullptr;
    if (int r = iio_device_get_trigger(dev, &trigger); r < 0 && r != -ENXIO)
        return std::unexpected(failure(r, "read the current trigger"));
    if (!trigger) {
        Result<unsigned> n = iioDeviceNumber(iio_device_get_id(dev));
        std::string wanted = fmt::format("{}-dev{}", info.device, n ? *n : 0);
        trigger = iio_context_find_device(device_->context(), wanted.c_str());
        if (!trigger)
            return fail(-ENXIO, fmt::format("Device {} has no trigger {}", info.device, wanted));
        if (int r = iio_device_set_trigger(dev, trigger); r < 0)
            return std::unexpected(failure(r, "set the trigger " + wanted));
    }
    const char* trigName = iio_device_get_name(trigger);
    info.trigger = trigName ? trigName : iio_device_get_id(trigger);
    return {};
}

Result<void> IioBufferedSource::createBuffer() {
    SourceInfo& info = device_->info();
    const iio_device* dev = device_->device();
    unsigned channels = iio_device_get_channels_count(dev);
    for (unsigned i = 0; i < channels; ++i)
        iio_channel_disable(iio_device_get_channel(dev, i));
    for (size_t i = 0; i < IioDevice::kAxes.size(); ++i)
        iio_channel_enable(device_->axis(i));
    if (iio_channel* ts = device_->timestamp())
        iio_channel_enable(ts);
    tempInBuffer_ = false;
    if (iio_channel* temp = device_->temperature(); temp && iio_channel_is_scan_element(temp)) {
        // Optional: a format we cannot store leaves the samples without it.
        if (Result<ScanElement> r = scanElementOf(temp, "temp", 16); r) {
            iio_channel_enable(temp);
            tempInBuffer_ = true;
        } else {
            log::warning("Device {}: {}; streaming without the temperature", info.device,
                         r.error().message);
        }
    }
    info.temperature = tempInBuffer_;
    enableGyro();

    info.bufferSamples = refillSamples();
    // The same time's worth of kernel buffer whatever the refill size: a
    // small refill needs many blocks.
    const int64_t refillNs = periodNs_ * int64_t(info.bufferSamples);
    const auto blocks = unsigned(std::clamp<int64_t>(
        (kKernelBufferNs + refillNs - 1) / std::max<int64_t>(1, refillNs), kMinKernelBlocks, 4096));
    info.kernelSamples = info.bufferSamples * blocks;
    if (int r = iio_device_set_kernel_buffers_count(dev, blocks); r < 0)
        log::debug("Device {}: cannot set the kernel buffer count: {}", info.device, errnoText(r));
    errno = 0;
    buffer_.reset(iio_device_create_buffer(dev, info.bufferSamples, false));
    if (!buffer_) {
        int err = errno ? errno : EIO;
        return std::unexpected(failure(-err, "create the capture buffer"));
    }
    if (Result<void> r = placeElements(); !r)
        return r;

    pollFd_ = iio_buffer_get_poll_fd(buffer_.get());
    if (pollFd_ >= 0 && iio_buffer_set_blocking_mode(buffer_.get(), false) == 0) {
        timerPaced_ = false;
        if (Result<void> r = watch(pollFd_); !r)
            return r;
    } else {
        pollFd_ = -1;
        // No pollable fd (the network backend): refill on a clock, one
        // buffer's worth of samples per tick, so a refill rarely waits.
        timerPaced_ = true;
        // A refill then blocks the caller's loop: bound it to about a second
        // rather than the network backend's 5 s, so a lost device is noticed.
        if (int r = iio_context_set_timeout(
                device_->context(), unsigned(std::max<int64_t>(1000, 4 * refillNs / 1'000'000)));
            r < 0)
            log::debug("Device {}: cannot set the refill timeout: {}", info.device, errnoText(r));
        Result<UniqueFd> t = iio::makeTimer(refillNs);
        if (!t)
            return std::unexpected(t.error());
        refillTimer_ = std::move(*t);
        if (Result<void> r = watch(refillTimer_.get()); !r)
            return r;
    }

    Result<UniqueFd> w = iio::makeTimer(kWatchdogIntervalNs);
    if (!w)
        return std::unexpected(w.error());
    watchdog_ = std::move(*w);
    return watch(watchdog_.get());
}

void IioBufferedSource::enableGyro() {
    SourceInfo& info = device_->info();
    gyroInBuffer_ = false;
    if (!device_->hasGyro() || !iio_channel_is_scan_element(device_->gyroAxis(0))) {
        info.gyro = false;
        return;
    }
    for (size_t i = 0; i < IioDevice::kGyroAxes.size(); ++i) {
        // Optional: a format we cannot store leaves the samples without it.
        if (Result<ScanElement> r =
                scanElementOf(device_->gyroAxis(i), IioDevice::kGyroAxes[i], 16);
            !r) {
            log::warning("Device {}: {}; streaming without the gyro", info.device,
                         r.error().message);
            info.gyro = false;
            return;
        }
    }
    for (size_t i = 0; i < IioDevice::kGyroAxes.size(); ++i)
        iio_channel_enable(device_->gyroAxis(i));
    gyroInBuffer_ = true;
    info.gyro = true;
}

Result<void> IioBufferedSource::placeElements() {
    iio_buffer* buffer = buffer_.get();
    std::array<std::optional<ScanElement>, 3> axes;
    for (size_t i = 0; i < axes.size(); ++i) {
        Result<ScanElement> e = placeScanElement(buffer, device_->axis(i), IioDevice::kAxes[i], 16);
        if (!e)
            return std::unexpected(e.error());
        axes[i] = *e;
    }
    RecordLayout layout{{*axes[0], *axes[1], *axes[2]}, std::nullopt, std::nullopt, std::nullopt};
    if (iio_channel* ts = device_->timestamp()) {
        Result<ScanElement> e = placeScanElement(buffer, ts, "timestamp", 64);
        if (!e)
            return std::unexpected(e.error());
        layout.timestamp = *e;
    }
    if (tempInBuffer_) {
        Result<ScanElement> e = placeScanElement(buffer, device_->temperature(), "temp", 16);
        if (!e)
            return std::unexpected(e.error());
        layout.temperature = *e;
    }
    if (gyroInBuffer_) {
        std::array<std::optional<ScanElement>, 3> gyro;
        for (size_t i = 0; i < gyro.size(); ++i) {
            Result<ScanElement> e =
                placeScanElement(buffer, device_->gyroAxis(i), IioDevice::kGyroAxes[i], 16);
            if (!e)
                return std::unexpected(e.error());
            gyro[i] = *e;
        }
        layout.gyro = std::array<ScanElement, 3>{*gyro[0], *gyro[1], *gyro[2]};
    }
    layout_ = layout;
    return {};
}

Result<void> IioBufferedSource::setRefillLatency(std::chrono::nanoseconds latency) {
    refillLatency_ = std::max(std::chrono::nanoseconds{0}, latency);
    const size_t before = info().bufferSamples;
    if (!buffer_ || refillSamples() == before)
        return {};
    // What is decoded, and what the kernel holds now, survive the new buffer.
    std::vector<Sample> kept(pending_.begin() + std::ptrdiff_t(pendingPos_), pending_.end());
    if (!timerPaced_) {
        const size_t maxRefills = info().kernelSamples / std::max<size_t>(1, before) + 1;
        for (size_t i = 0; i < maxRefills; ++i) {
            if (Result<void> r = refill(); !r) {
                stop();
                return r;
            }
            kept.insert(kept.end(), pending_.begin(), pending_.end());
            if (pending_.size() < before)
                break;
        }
    }
    buffer_.reset(); // its poll fd leaves the epoll set as libiio closes it
    pollFd_ = -1;
    refillTimer_.reset();
    watchdog_.reset();
    if (Result<void> r = createBuffer(); !r) {
        stop();
        return r;
    }
    pending_ = std::move(kept);
    pendingPos_ = 0;
    drainedSinceEmpty_ = 0;
    overrunCounted_ = false;
    updatePendingEvent();
    log::info("Device {}: {} samples per refill (was {})", info().device, info().bufferSamples,
              before);
    return {};
}

void IioBufferedSource::stop() {
    buffer_.reset();
    layout_.reset();
    epoll_.reset();
    refillTimer_.reset();
    watchdog_.reset();
    pendingEvent_.reset();
    pending_.clear();
    pendingPos_ = 0;
    pendingSignalled_ = false;
    pollFd_ = -1;
    steps_.clear();
    havePrevious_ = false;
    drainedSinceEmpty_ = 0;
    overrunCounted_ = false;
}

Result<void> IioBufferedSource::refill() {
    pending_.clear();
    pendingPos_ = 0;
    iio_buffer* buffer = buffer_.get();
    ssize_t r = iio_buffer_refill(buffer);
    if (r == -EAGAIN) {
        drainedSinceEmpty_ = 0;
        overrunCounted_ = false;
        return {};
    }
    if (r < 0)
        return std::unexpected(failure(int(r), "read samples"));

    auto* end = static_cast<const uint8_t*>(iio_buffer_end(buffer));
    const ptrdiff_t step = iio_buffer_step(buffer);
    const RecordLayout& layout = *layout_;
    for (auto* record = static_cast<const uint8_t*>(iio_buffer_start(buffer));
         step > 0 && record + step <= end; record += step) {
        Sample s;
        for (size_t i = 0; i < layout.axes.size(); ++i)
            s.counts[i] = toCount(layout.axes[i].decode(record));
        s.timestampNs = layout.timestamp ? layout.timestamp->decode(record) : 0;
        if (layout.temperature)
            s.temperatureC = device_->temperatureC(layout.temperature->decode(record));
        if (layout.gyro) {
            const std::array<ScanElement, 3>& g = *layout.gyro;
            s.gyroCounts =
                std::array<int16_t, 3>{toCount(g[0].decode(record)), toCount(g[1].decode(record)),
                                       toCount(g[2].decode(record))};
        }
        pending_.push_back(s);
    }
    if (!layout.timestamp) {
        // No timestamp channel: the records are one period apart and the
        // last one is about now.
        int64_t now = nowNs(CLOCK_REALTIME);
        for (size_t i = 0; i < pending_.size(); ++i)
            pending_[i].timestampNs = now - int64_t(pending_.size() - 1 - i) * periodNs_;
    }

    // Draining a whole kernel buffer in one go means it was full, and the
    // driver dropped what came after: count it once per episode.  Full
    // refills that follow each other faster than the sensor fills them are
    // one backlog being drained (a refill that keeps up comes one refill
    // period after the last).
    const size_t bufferSamples = device_->info().bufferSamples;
    const int64_t now = nowNs(CLOCK_MONOTONIC);
    const bool backlog = pending_.size() == bufferSamples &&
                         now - lastRefillMonoNs_ < periodNs_ * int64_t(bufferSamples) / 2;
    lastRefillMonoNs_ = now;
    drainedSinceEmpty_ = backlog ? drainedSinceEmpty_ + pending_.size() : pending_.size();
    if (!overrunCounted_ && drainedSinceEmpty_ >= device_->info().kernelSamples) {
        ++stats_.overruns;
        overrunCounted_ = true;
    }
    if (!backlog && pending_.size() < bufferSamples)
        overrunCounted_ = false;
    return {};
}

Result<size_t> IioBufferedSource::read(std::span<Sample> out) {
    if (!epoll_)
        return fail(-EBADFD, fmt::format("Device {} is not streaming", info().device));
    // Timer ticks must be consumed, or fd() would stay readable and spin
    // the caller's loop.  With a poll fd (the local backend), a wake-up is
    // nearly always the kernel's (the watermark reached): refill at once,
    // without asking the epoll set which member woke us, and look at the
    // watchdog only when there was nothing to read.  One refill per call:
    // a kernel buffer holding more keeps the poll fd readable, and the
    // caller comes back (level-triggered).
    bool dataReady = !timerPaced_;
    bool watchdogFired = false;
    if (timerPaced_) {
        std::array<epoll_event, 4> events;
        int ready = epoll_wait(epoll_.get(), events.data(), int(events.size()), 0);
        for (int i = 0; i < ready; ++i) {
            int fd = events[size_t(i)].data.fd;
            if (fd == watchdog_.get())
                watchdogFired = iio::timerExpirations(fd) > 0;
            else if (fd == refillTimer_.get())
                dataReady = iio::timerExpirations(fd) > 0;
        }
    }

    size_t count = 0;
    bool refilled = false;
    while (count < out.size()) {
        if (pendingPos_ == pending_.size()) {
            if (!dataReady || refilled)
                break;
            if (Result<void> r = refill(); !r)
                return std::unexpected(r.error());
            refilled = true;
            if (pending_.empty())
                break;
        }
        while (count < out.size() && pendingPos_ < pending_.size()) {
            if (device_->timestamp())
                measureRate(pending_[pendingPos_].timestampNs);
            deliver(pending_[pendingPos_++], out, count);
        }
    }
    updatePendingEvent();
    // A short refill means the watermark did not wake us: the watchdog did
    // (or decoded samples waiting); its tick is consumed here (a read that
    // finds none fails with EAGAIN, on these rare wake-ups only).
    if (!timerPaced_ && refilled && pending_.size() < info().bufferSamples)
        watchdogFired = iio::timerExpirations(watchdog_.get()) > 0;
    if (count > 0)
        lastSampleMonoNs_ = nowNs(CLOCK_MONOTONIC);
    else if (watchdogFired)
        if (Result<void> r = checkSilence(); !r)
            return std::unexpected(r.error());
    return count;
}

void IioBufferedSource::measureRate(int64_t timestampNs) {
    // Checked, not trusted: a driver may report one sampling_frequency and
    // deliver another (333 Hz reported, 48/s delivered).  The median step
    // of a window is the delivered period: lost samples (a few long steps)
    // and repeats (a few short ones) do not move it.  Without a timestamp
    // channel the stamps are our own, spaced by the reported period, and
    // tell nothing, so this runs only with one.
    if (!havePrevious_ || timestampNs <= previousNs_) {
        // The first sample, or a clock step back: start a window afresh.
        havePrevious_ = true;
        previousNs_ = timestampNs;
        windowStartNs_ = timestampNs;
        steps_.clear();
        return;
    }
    steps_.push_back(timestampNs - previousNs_);
    previousNs_ = timestampNs;
    if (timestampNs - windowStartNs_ < kRateWindowNs || steps_.size() < 8)
        return;
    auto middle = steps_.begin() + std::ptrdiff_t(steps_.size() / 2);
    std::nth_element(steps_.begin(), middle, steps_.end());
    const double measuredHz = 1e9 / double(*middle);
    steps_.clear();
    windowStartNs_ = timestampNs;

    SourceInfo& info = device_->info();
    // Against the reported rate first: once the driver delivers what it
    // says again, that is the rate, exactly.
    const bool matchesReported =
        std::abs(measuredHz - reportedRateHz_) <= kRateTolerance * reportedRateHz_;
    const double rate = matchesReported ? reportedRateHz_ : std::round(measuredHz * 10) / 10;
    if (rate == info.rateHz)
        return;
    if (matchesReported)
        log::notice("Device {}: the timestamps agree with sampling_frequency again ({} Hz)",
                    info.device, rate);
    else
        log::warning("Device {}: sampling_frequency says {} Hz but the timestamps say {}/s; "
                     "using the measured rate",
                     info.device, reportedRateHz_, rate);
    info.rateHz = rate;
    periodNs_ = std::llround(1e9 / rate);
    // Gaps counted against a wrong period were not gaps: count afresh.
    tracker_ = TimestampTracker(periodNs_);
}

void IioBufferedSource::updatePendingEvent() {
    // Keep fd() readable while decoded samples wait for a bigger out span.
    bool waiting = pendingPos_ < pending_.size();
    if (waiting == pendingSignalled_)
        return;
    uint64_t value = 1;
    ssize_t r = waiting ? ::write(pendingEvent_.get(), &value, sizeof(value))
                        : ::read(pendingEvent_.get(), &value, sizeof(value));
    if (r < 0 && errno != EAGAIN)
        log::debug("Device {}: eventfd failed: {}", info().device, errnoText(errno));
    pendingSignalled_ = waiting;
}

Result<void> IioBufferedSource::checkSilence() {
    const int64_t silence = nowNs(CLOCK_MONOTONIC) - lastSampleMonoNs_;
    const SourceInfo& info = device_->info();
    // A tick that finds two refills' worth of silence asks whether the
    // device is still there (one read of its name in sysfs, only while it is
    // quiet): an unplugged sensor is declared gone within a tick of its last
    // samples, not after the two seconds a present but silent one gets.
    const int64_t refillNs = std::max<int64_t>(1, int64_t(info.bufferSamples)) * periodNs_;
    if (silence < 2 * refillNs)
        return {};
    if (!device_->present())
        return fail(-ENODEV, fmt::format("Device {} ({}) went away", info.device, info.uri));
    if (silence < std::max(kMinSilenceNs, 20 * periodNs_))
        return {};
    return fail(-ETIMEDOUT, fmt::format("Device {} sent no samples for {:.1f} s", info.device,
                                        double(silence) * 1e-9));
}

} // namespace accel
