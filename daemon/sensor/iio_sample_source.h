// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"
#include "base/unique_fd.h"
#include "sensor/sample_source.h"
#include "sensor/timestamp_tracker.h"

// libiio's types, so that only iio_sample_source.cpp includes <iio.h>.
struct iio_buffer;
struct iio_channel;
struct iio_context;
struct iio_device;

namespace accel {

/*
 * An inv_mpu6050-family accelerometer read through libiio 0.24.
 *
 * Buffered (the normal case): the driver's own trigger, a non-blocking
 * libiio buffer of accel x/y/z + timestamp, decoded with the scan elements'
 * formats (iio_channel_convert), never a hard-coded layout.  Polled (a device
 * without a buffer): the raw attributes, paced by a timerfd.
 *
 * fd() is an epoll descriptor gathering everything that can make read()
 * useful: the buffer's poll fd, decoded samples still waiting, and a
 * watchdog timer.  A device that vanishes leaves its buffer silent (the
 * kernel never wakes poll() after an unbind), so the watchdog probes the
 * device after a silence and read() then fails with -ENODEV.
 */
class IioSampleSource final : public SampleSource {
public:
    static Result<std::unique_ptr<IioSampleSource>> open(const SourceConfig& config);
    ~IioSampleSource() override;

    Result<void> start(double rateHz) override;
    void stop() override;
    int fd() const override { return epoll_.get(); }
    Result<size_t> read(std::span<Sample> out) override;
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override;

    // Samples per refill at a rate: about 40 ms of data, at least one, so
    // that even a blocking refill finishes well within libiio's 1 s timeout.
    static size_t samplesPerRefill(double rateHz);
    // The kernel buffer holds this many refills (libiio's "blocks"): about
    // 2.5 s of data, slack for a loaded event loop before samples are lost.
    static constexpr unsigned kKernelBlocks = 64;
    // After this much silence the device is probed (and declared gone).
    static constexpr int64_t kMinSilenceNs = 2'000'000'000;

private:
    struct ContextDeleter {
        void operator()(iio_context* ctx) const;
    };

    IioSampleSource() = default;

    Result<void> readDeviceInfo();
    Result<void> readScale();
    Result<void> setRate(double rateHz);
    Result<void> startBuffered();
    Result<void> startPolled();
    Result<void> watch(int fd);
    Result<size_t> readBuffered(std::span<Sample> out);
    Result<size_t> readPolled(std::span<Sample> out);
    Result<void> refill();
    Result<void> checkSilence();
    void deliver(const Sample& sample, std::span<Sample> out, size_t& count);
    void updatePendingEvent();
    bool present() const;
    Error failure(int code, const std::string& what);

    std::unique_ptr<iio_context, ContextDeleter> ctx_;
    const iio_device* dev_ = nullptr;
    std::array<iio_channel*, 3> accel_{};
    iio_channel* timestamp_ = nullptr;
    iio_buffer* buffer_ = nullptr;
    int pollFd_ = -1;         // the buffer's, owned by libiio
    bool timerPaced_ = false; // no poll fd (network backend): refill on a timer

    UniqueFd epoll_;
    UniqueFd timer_;    // polled mode: the sample clock; timer-paced: the refill clock
    UniqueFd watchdog_; // buffered mode: checks for silence
    UniqueFd pendingEvent_;
    std::vector<Sample> pending_;
    size_t pendingPos_ = 0;
    bool pendingSignalled_ = false;

    SourceInfo info_;
    SourceStats stats_;
    TimestampTracker tracker_;
    int64_t periodNs_ = 0;
    int64_t lastSampleMonoNs_ = 0;
    size_t drainedSinceEmpty_ = 0;
    bool overrunCounted_ = false;
};

} // namespace accel
