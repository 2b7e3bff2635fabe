// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/iio_sample_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <string_view>

#include <fmt/core.h>
#include <iio.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/timerfd.h>

#include "base/log.h"
#include "base/number_format.h"
#include "sensor/iio_text.h"
#include "sensor/inv_mpu6050_family.h"

namespace accel {

namespace {

constexpr std::array<const char*, 3> kAxes = {"accel_x", "accel_y", "accel_z"};
constexpr double kMinRateHz = 4; // the driver's sampling_frequency range
constexpr double kMaxRateHz = 1000;
constexpr int64_t kWatchdogIntervalNs = 500'000'000;

std::string errnoText(int code) {
    char buf[256];
    iio_strerror(code < 0 ? -code : code, buf, sizeof(buf));
    return buf;
}

int64_t nowNs(clockid_t clock) {
    timespec ts{};
    clock_gettime(clock, &ts);
    return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// An attribute as text; libiio has already dropped the trailing newline.
Result<std::string> readAttr(const iio_device* dev, const iio_channel* chn, const char* attr) {
    char buf[512];
    ssize_t n = chn ? iio_channel_attr_read(chn, attr, buf, sizeof(buf))
                    : iio_device_attr_read(dev, attr, buf, sizeof(buf));
    if (n < 0)
        return fail(int(n), errnoText(int(n)));
    return std::string(buf);
}

Result<UniqueFd> makeTimer(int64_t intervalNs) {
    UniqueFd fd(timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC));
    if (!fd)
        return fail(-errno, "Failed to create a timerfd: " + errnoText(errno));
    itimerspec spec{};
    spec.it_interval.tv_sec = intervalNs / 1'000'000'000;
    spec.it_interval.tv_nsec = intervalNs % 1'000'000'000;
    spec.it_value = spec.it_interval;
    if (timerfd_settime(fd.get(), 0, &spec, nullptr) < 0)
        return fail(-errno, "Failed to arm a timerfd: " + errnoText(errno));
    return fd;
}

// Expirations since the last call, 0 if none (the fds are non-blocking).
uint64_t timerExpirations(int fd) {
    uint64_t n = 0;
    if (::read(fd, &n, sizeof(n)) != sizeof(n))
        return 0;
    return n;
}

// Checks that a scan element decodes into what the code stores.
Result<void> checkFormat(const iio_channel* chn, const char* name, unsigned maxBits) {
    const iio_data_format* f = iio_channel_get_data_format(chn);
    bool storageOk = f->length == 16 || f->length == 32 || f->length == 64;
    if (!storageOk || f->bits > maxBits || f->bits == 0 || !f->is_signed || f->repeat > 1)
        return fail(-ENOTSUP, fmt::format("Unsupported scan format for {}: {}e:{}{}/{}>>{}", name,
                                          f->is_be ? 'b' : 'l', f->is_signed ? 's' : 'u', f->bits,
                                          f->length, f->shift));
    return {};
}

// One element of a scan record, converted by libiio to a host integer.
int64_t convertElement(const iio_channel* chn, const void* src) {
    const iio_data_format* f = iio_channel_get_data_format(chn);
    switch (f->length) {
    case 16: {
        int16_t v;
        iio_channel_convert(chn, &v, src);
        return v;
    }
    case 32: {
        int32_t v;
        iio_channel_convert(chn, &v, src);
        return v;
    }
    default: {
        int64_t v;
        iio_channel_convert(chn, &v, src);
        return v;
    }
    }
}

int16_t toCount(int64_t v) {
    return static_cast<int16_t>(std::clamp<int64_t>(v, INT16_MIN, INT16_MAX));
}

const iio_device* findDevice(const iio_context* ctx, const std::string& wanted, std::string& seen) {
    if (!wanted.empty())
        return iio_context_find_device(ctx, wanted.c_str()); // id, label or name
    unsigned count = iio_context_get_devices_count(ctx);
    for (unsigned i = 0; i < count; ++i) {
        const iio_device* dev = iio_context_get_device(ctx, i);
        const char* name = iio_device_get_name(dev);
        if (!name || iio_device_is_trigger(dev))
            continue;
        if (isInvMpu6050Family(name))
            return dev;
        seen += seen.empty() ? name : std::string(", ") + name;
    }
    return nullptr;
}

} // namespace

void IioSampleSource::ContextDeleter::operator()(iio_context* ctx) const {
    iio_context_destroy(ctx);
}

size_t IioSampleSource::samplesPerRefill(double rateHz) {
    return std::max<size_t>(1, size_t(std::lround(rateHz / 25)));
}

Result<std::unique_ptr<IioSampleSource>> IioSampleSource::open(const SourceConfig& config) {
    std::string uri = config.uri.empty() ? "local:" : config.uri;
    std::unique_ptr<IioSampleSource> self(new IioSampleSource());
    self->info_.uri = uri;

    errno = 0;
    self->ctx_.reset(iio_create_context_from_uri(uri.c_str()));
    if (!self->ctx_) {
        int err = errno ? errno : EIO;
        // No /sys/bus/iio at all: the iio core or the driver is not loaded.
        int code = err == ENOENT ? -ENODEV : -err;
        return fail(code,
                    fmt::format("Failed to create the IIO context {}: {}", uri, errnoText(err)));
    }

    std::string seen;
    self->dev_ = findDevice(self->ctx_.get(), config.device, seen);
    if (!self->dev_) {
        if (!config.device.empty())
            return fail(-ENODEV, fmt::format("No IIO device '{}' at {}", config.device, uri));
        return fail(-ENODEV, fmt::format("No inv_mpu6050-family device at {} (found: {})", uri,
                                         seen.empty() ? "none" : seen));
    }
    const char* name = iio_device_get_name(self->dev_);
    self->info_.device = name ? name : iio_device_get_id(self->dev_);

    if (Result<void> r = self->readDeviceInfo(); !r)
        return std::unexpected(r.error());
    return self;
}

Result<void> IioSampleSource::readDeviceInfo() {
    for (size_t i = 0; i < kAxes.size(); ++i) {
        accel_[i] = iio_device_find_channel(dev_, kAxes[i], false);
        if (!accel_[i])
            return fail(-ENOTSUP, fmt::format("Device {} has no {} channel (malformed device?)",
                                              info_.device, kAxes[i]));
    }
    timestamp_ = iio_device_find_channel(dev_, "timestamp", false);

    if (Result<void> r = readScale(); !r)
        return r;

    // The mount matrix is optional and only informative: a bad one is
    // reported but does not stop the sensor from streaming.
    if (Result<std::string> text = readAttr(dev_, accel_[0], "mount_matrix"); text) {
        if (Result<std::array<double, 9>> m = parseMountMatrix(*text); m)
            info_.mountMatrix = *m;
        else
            log::warning("Device {}: {}; assuming identity", info_.device, m.error().message);
    }
    return {};
}

Result<void> IioSampleSource::readScale() {
    Result<std::string> text = readAttr(dev_, accel_[0], "scale");
    if (!text)
        return std::unexpected(failure(text.error().code, "read in_accel_scale"));
    Result<double> value = parseIioScale(*text);
    if (!value)
        return fail(value.error(), fmt::format("Device {}", info_.device));
    info_.scale = *value;
    return {};
}

IioSampleSource::~IioSampleSource() {
    stop();
}

bool IioSampleSource::present() const {
    Result<std::string> name = readAttr(dev_, nullptr, "name");
    return name && *name == info_.device;
}

Error IioSampleSource::failure(int code, const std::string& what) {
    ++stats_.readErrors;
    if (!present())
        return Error{-ENODEV, fmt::format("Device {} ({}) went away", info_.device, info_.uri)};
    return Error{code, fmt::format("Failed to {} on {}: {}", what, info_.device, errnoText(code))};
}

Result<void> IioSampleSource::setRate(double rateHz) {
    if (!std::isfinite(rateHz) || rateHz < kMinRateHz || rateHz > kMaxRateHz)
        return fail(-EINVAL, fmt::format("Sampling rate {} Hz is outside the driver's {}-{} Hz",
                                         rateHz, kMinRateHz, kMaxRateHz));
    int r = iio_device_attr_write_longlong(dev_, "sampling_frequency", std::lround(rateHz));
    if (r < 0)
        return std::unexpected(failure(r, fmt::format("set sampling_frequency to {} Hz", rateHz)));
    // The driver rounds to 1 kHz / (divider + 1): report what it chose.
    Result<std::string> text = readAttr(dev_, nullptr, "sampling_frequency");
    if (!text)
        return std::unexpected(failure(text.error().code, "read sampling_frequency"));
    Result<double> chosen = parseIioFrequency(*text);
    if (!chosen)
        return fail(chosen.error(), fmt::format("Device {}", info_.device));
    info_.rateHz = *chosen;
    periodNs_ = std::llround(1e9 / *chosen);
    tracker_.setPeriod(periodNs_);
    return {};
}

Result<void> IioSampleSource::start(double rateHz) {
    stop();
    // The full-scale range may have changed since open (it is writable).
    if (Result<void> r = readScale(); !r)
        return r;
    if (Result<void> r = setRate(rateHz); !r)
        return r;

    epoll_.reset(epoll_create1(EPOLL_CLOEXEC));
    pendingEvent_.reset(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!epoll_ || !pendingEvent_) {
        int err = errno;
        stop();
        return fail(-err, "Failed to create the sensor's event fds: " + errnoText(err));
    }
    Result<void> started = iio_channel_is_scan_element(accel_[0]) ? startBuffered() : startPolled();
    if (started)
        started = watch(pendingEvent_.get());
    if (!started) {
        stop();
        return started;
    }
    tracker_.restart();
    lastSampleMonoNs_ = nowNs(CLOCK_MONOTONIC);
    return {};
}

Result<void> IioSampleSource::watch(int fd) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = fd;
    if (epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev) < 0)
        return fail(-errno, "Failed to watch a sensor fd: " + errnoText(errno));
    return {};
}

Result<void> IioSampleSource::startBuffered() {
    for (size_t i = 0; i < kAxes.size(); ++i)
        if (Result<void> r = checkFormat(accel_[i], kAxes[i], 16); !r)
            return r;
    if (timestamp_ && !iio_channel_is_scan_element(timestamp_))
        timestamp_ = nullptr;
    if (timestamp_)
        if (Result<void> r = checkFormat(timestamp_, "timestamp", 64); !r)
            return r;

    // The driver's trigger is its default; set it only if someone changed it.
    const iio_device* trigger = nullptr;
    if (int r = iio_device_get_trigger(dev_, &trigger); r < 0 && r != -ENXIO)
        return std::unexpected(failure(r, "read the current trigger"));
    if (!trigger) {
        Result<unsigned> n = iioDeviceNumber(iio_device_get_id(dev_));
        std::string wanted = fmt::format("{}-dev{}", info_.device, n ? *n : 0);
        trigger = iio_context_find_device(ctx_.get(), wanted.c_str());
        if (!trigger)
            return fail(-ENXIO, fmt::format("Device {} has no trigger {}", info_.device, wanted));
        if (int r = iio_device_set_trigger(dev_, trigger); r < 0)
            return std::unexpected(failure(r, "set the trigger " + wanted));
    }
    const char* trigName = iio_device_get_name(trigger);
    info_.trigger = trigName ? trigName : iio_device_get_id(trigger);

    unsigned channels = iio_device_get_channels_count(dev_);
    for (unsigned i = 0; i < channels; ++i)
        iio_channel_disable(iio_device_get_channel(dev_, i));
    for (iio_channel* chn : accel_)
        iio_channel_enable(chn);
    if (timestamp_)
        iio_channel_enable(timestamp_);

    info_.bufferSamples = samplesPerRefill(info_.rateHz);
    if (int r = iio_device_set_kernel_buffers_count(dev_, kKernelBlocks); r < 0)
        log::debug("Device {}: cannot set the kernel buffer count: {}", info_.device, errnoText(r));
    errno = 0;
    buffer_ = iio_device_create_buffer(dev_, info_.bufferSamples, false);
    if (!buffer_) {
        int err = errno ? errno : EIO;
        return std::unexpected(failure(-err, "create the capture buffer"));
    }
    info_.buffered = true;

    pollFd_ = iio_buffer_get_poll_fd(buffer_);
    if (pollFd_ >= 0 && iio_buffer_set_blocking_mode(buffer_, false) == 0) {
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
        int64_t refillNs = periodNs_ * int64_t(info_.bufferSamples);
        if (int r = iio_context_set_timeout(
                ctx_.get(), unsigned(std::max<int64_t>(1000, 4 * refillNs / 1'000'000)));
            r < 0)
            log::debug("Device {}: cannot set the refill timeout: {}", info_.device, errnoText(r));
        Result<UniqueFd> t = makeTimer(refillNs);
        if (!t)
            return std::unexpected(t.error());
        timer_ = std::move(*t);
        if (Result<void> r = watch(timer_.get()); !r)
            return r;
    }

    Result<UniqueFd> w = makeTimer(kWatchdogIntervalNs);
    if (!w)
        return std::unexpected(w.error());
    watchdog_ = std::move(*w);
    return watch(watchdog_.get());
}

Result<void> IioSampleSource::startPolled() {
    info_.buffered = false;
    info_.trigger.clear();
    info_.bufferSamples = 0;
    Result<UniqueFd> t = makeTimer(periodNs_);
    if (!t)
        return std::unexpected(t.error());
    timer_ = std::move(*t);
    return watch(timer_.get());
}

void IioSampleSource::stop() {
    if (buffer_) {
        iio_buffer_destroy(buffer_); // disables the kernel buffer
        buffer_ = nullptr;
    }
    epoll_.reset();
    timer_.reset();
    watchdog_.reset();
    pendingEvent_.reset();
    pending_.clear();
    pendingPos_ = 0;
    pendingSignalled_ = false;
    pollFd_ = -1;
    drainedSinceEmpty_ = 0;
    overrunCounted_ = false;
}

SourceStats IioSampleSource::stats() const {
    SourceStats s = stats_;
    s.gaps = tracker_.gaps();
    s.lostSamples = tracker_.lostSamples();
    s.backwardSteps = tracker_.backwardSteps();
    return s;
}

Result<size_t> IioSampleSource::read(std::span<Sample> out) {
    if (!epoll_)
        return fail(-EBADFD, fmt::format("Device {} is not streaming", info_.device));
    Result<size_t> n = info_.buffered ? readBuffered(out) : readPolled(out);
    if (n && *n > 0)
        lastSampleMonoNs_ = nowNs(CLOCK_MONOTONIC);
    return n;
}

void IioSampleSource::deliver(const Sample& sample, std::span<Sample> out, size_t& count) {
    tracker_.observe(sample.timestampNs);
    ++stats_.samples;
    out[count++] = sample;
}

Result<void> IioSampleSource::refill() {
    pending_.clear();
    pendingPos_ = 0;
    ssize_t r = iio_buffer_refill(buffer_);
    if (r == -EAGAIN) {
        drainedSinceEmpty_ = 0;
        overrunCounted_ = false;
        return {};
    }
    if (r < 0)
        return std::unexpected(failure(int(r), "read samples"));

    // Walk the records with libiio's own layout (first/step/end), each
    // element where the scan elements put it.
    auto* end = static_cast<const uint8_t*>(iio_buffer_end(buffer_));
    ptrdiff_t step = iio_buffer_step(buffer_);
    auto* record = static_cast<const uint8_t*>(iio_buffer_start(buffer_));
    std::array<ptrdiff_t, 3> offset;
    for (size_t i = 0; i < offset.size(); ++i)
        offset[i] = static_cast<const uint8_t*>(iio_buffer_first(buffer_, accel_[i])) - record;
    ptrdiff_t tsOffset =
        timestamp_ ? static_cast<const uint8_t*>(iio_buffer_first(buffer_, timestamp_)) - record
                   : 0;
    for (; step > 0 && record + step <= end; record += step) {
        Sample s;
        for (size_t i = 0; i < offset.size(); ++i)
            s.counts[i] = toCount(convertElement(accel_[i], record + offset[i]));
        s.timestampNs = timestamp_ ? convertElement(timestamp_, record + tsOffset) : 0;
        pending_.push_back(s);
    }
    if (!timestamp_) {
        // No timestamp channel: the records are one period apart and the
        // last one is about now.
        int64_t now = nowNs(CLOCK_REALTIME);
        for (size_t i = 0; i < pending_.size(); ++i)
            pending_[i].timestampNs = now - int64_t(pending_.size() - 1 - i) * periodNs_;
    }

    // Draining a whole kernel buffer in one go means it was full, and the
    // driver dropped what came after: count it once per episode.
    drainedSinceEmpty_ += pending_.size();
    if (!overrunCounted_ && drainedSinceEmpty_ >= info_.bufferSamples * kKernelBlocks) {
        ++stats_.overruns;
        overrunCounted_ = true;
    }
    if (pending_.size() < info_.bufferSamples) {
        drainedSinceEmpty_ = 0;
        overrunCounted_ = false;
    }
    return {};
}

Result<size_t> IioSampleSource::readBuffered(std::span<Sample> out) {
    // One call tells which of fd()'s members are ready; only those are
    // touched.  Timer ticks must be consumed, or fd() would stay readable
    // and spin the caller's loop.
    std::array<epoll_event, 4> events;
    int ready = epoll_wait(epoll_.get(), events.data(), int(events.size()), 0);
    bool dataReady = false;
    bool watchdogFired = false;
    for (int i = 0; i < ready; ++i) {
        int fd = events[size_t(i)].data.fd;
        if (fd == watchdog_.get())
            watchdogFired = timerExpirations(fd) > 0;
        else if (fd == timer_.get())
            dataReady = timerExpirations(fd) > 0;
        else if (fd == pollFd_)
            dataReady = true;
    }

    size_t count = 0;
    while (count < out.size()) {
        if (pendingPos_ == pending_.size()) {
            if (!dataReady)
                break;
            if (Result<void> r = refill(); !r)
                return std::unexpected(r.error());
            // A short refill drained the kernel buffer: no need to ask again.
            dataReady = !timerPaced_ && pending_.size() == info_.bufferSamples;
            if (pending_.empty())
                break;
        }
        while (count < out.size() && pendingPos_ < pending_.size())
            deliver(pending_[pendingPos_++], out, count);
    }
    updatePendingEvent();
    if (count == 0 && watchdogFired)
        if (Result<void> r = checkSilence(); !r)
            return std::unexpected(r.error());
    return count;
}

void IioSampleSource::updatePendingEvent() {
    // Keep fd() readable while decoded samples wait for a bigger out span.
    bool waiting = pendingPos_ < pending_.size();
    if (waiting == pendingSignalled_)
        return;
    uint64_t value = 1;
    ssize_t r = waiting ? ::write(pendingEvent_.get(), &value, sizeof(value))
                        : ::read(pendingEvent_.get(), &value, sizeof(value));
    if (r < 0 && errno != EAGAIN)
        log::debug("Device {}: eventfd failed: {}", info_.device, errnoText(errno));
    pendingSignalled_ = waiting;
}

Result<void> IioSampleSource::checkSilence() {
    int64_t silence = nowNs(CLOCK_MONOTONIC) - lastSampleMonoNs_;
    if (silence < std::max(kMinSilenceNs, 20 * periodNs_))
        return {};
    if (!present())
        return fail(-ENODEV, fmt::format("Device {} ({}) went away", info_.device, info_.uri));
    return fail(-ETIMEDOUT, fmt::format("Device {} sent no samples for {:.1f} s", info_.device,
                                        double(silence) * 1e-9));
}

Result<size_t> IioSampleSource::readPolled(std::span<Sample> out) {
    uint64_t ticks = timerExpirations(timer_.get());
    if (ticks == 0 || out.empty())
        return 0;
    if (ticks > 1)
        stats_.overruns += ticks - 1; // the loop was late: those samples were never read
    Sample s;
    for (size_t i = 0; i < kAxes.size(); ++i) {
        Result<std::string> text = readAttr(dev_, accel_[i], "raw");
        if (!text)
            return std::unexpected(
                failure(text.error().code, fmt::format("read in_{}_raw", kAxes[i])));
        std::optional<long long> v = parseInteger(*text);
        if (!v || *v < INT16_MIN || *v > INT16_MAX) {
            ++stats_.readErrors;
            return fail(-EINVAL, fmt::format("Device {}: invalid in_{}_raw '{}'", info_.device,
                                             kAxes[i], *text));
        }
        s.counts[i] = int16_t(*v);
    }
    // Raw reads carry no driver timestamp; the driver's clock is realtime.
    s.timestampNs = nowNs(CLOCK_REALTIME);
    size_t count = 0;
    deliver(s, out, count);
    return count;
}

Result<std::unique_ptr<SampleSource>> openIioSource(const SourceConfig& config) {
    Result<std::unique_ptr<IioSampleSource>> source = IioSampleSource::open(config);
    if (!source)
        return std::unexpected(source.error());
    return std::unique_ptr<SampleSource>(std::move(*source));
}

} // namespace accel
