// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "base/unique_fd.h"
#include "sensor/iio_device.h"
#include "sensor/scan_element.h"

struct iio_buffer;

namespace accel {

/*
 * Buffered capture (the normal case): the driver's own trigger, a
 * non-blocking libiio buffer of accel x/y/z (+ the die temperature where it
 * is a scan element: accel + temp is one of the driver's scan masks, and its
 * two bytes fill the padding before the timestamp, so it costs no wake-up
 * and no record size) (+ the gyro's anglvel x/y/z where the device has them:
 * accel + gyro + temp is the driver's full scan mask, 24 bytes a record, so
 * no demux) + timestamp, decoded with the scan elements' formats
 * (scan_element.h), never a hard-coded layout.
 *
 * fd() is an epoll descriptor gathering everything that can make read()
 * useful: the buffer's poll fd (or, on the network backend, which has none,
 * a refill clock), decoded samples still waiting, and a watchdog timer.  A
 * device that vanishes leaves its buffer silent (the kernel never wakes
 * poll() after an unbind), so a watchdog tick that finds two refills' worth
 * of silence probes the device, and read() then fails with -ENODEV; a
 * device still there but silent for kMinSilenceNs fails with -ETIMEDOUT.
 */
class IioBufferedSource final : public IioSource {
public:
    explicit IioBufferedSource(std::unique_ptr<IioDevice> device);
    ~IioBufferedSource() override;

    Result<void> start(double rateHz) override;
    void stop() override;
    int fd() const override { return epoll_.get(); }
    Result<size_t> read(std::span<Sample> out) override;
    // Re-creates the buffer when the refill size changes (libiio fixes it,
    // and the local backend's kernel watermark, at creation): what the
    // kernel holds is read first, so only the samples of the re-creation
    // itself (a few sysfs writes) are missed.
    Result<void> setRefillLatency(std::chrono::nanoseconds latency) override;

    // Samples per refill at a rate without a latency set: about 40 ms of
    // data, at least one, so that even a blocking refill finishes well
    // within libiio's 1 s timeout.
    static size_t samplesPerRefill(double rateHz);
    // Samples per refill for a latency at a sample period.
    static size_t samplesForLatency(std::chrono::nanoseconds latency, int64_t periodNs);
    // The kernel buffer holds about this much data whatever the refill
    // size (libiio's "blocks" of one refill each): slack for a loaded event
    // loop before samples are lost.
    static constexpr int64_t kKernelBufferNs = 2'560'000'000;
    static constexpr unsigned kMinKernelBlocks = 4;
    // After this much silence a device still present is declared stalled.
    static constexpr int64_t kMinSilenceNs = 2'000'000'000;
    // The delivered rate is measured over windows of at least this long
    // (and 8 steps) of driver timestamps; a rate off sampling_frequency by
    // more than kRateTolerance is reported and used instead.
    static constexpr int64_t kRateWindowNs = 1'000'000'000;
    static constexpr double kRateTolerance = 0.10;

private:
    struct BufferDeleter {
        void operator()(iio_buffer* buffer) const;
    };

    Result<void> selectTrigger();
    Result<void> createBuffer();
    Result<void> placeElements();
    void enableGyro();
    size_t refillSamples() const;
    Result<void> watch(int fd);
    Result<void> refill();
    Result<void> checkSilence();
    void updatePendingEvent();
    void measureRate(int64_t timestampNs);

    // Destroying the buffer disables the kernel's: before the device goes.
    std::unique_ptr<iio_buffer, BufferDeleter> buffer_;
    // Where each element sits in the buffer's records: fixed while it exists.
    struct RecordLayout {
        std::array<ScanElement, 3> axes;
        std::optional<ScanElement> timestamp;
        std::optional<ScanElement> temperature;
        std::optional<std::array<ScanElement, 3>> gyro;
    };
    std::optional<RecordLayout> layout_;
    int pollFd_ = -1;                           // the buffer's, owned by libiio
    bool timerPaced_ = false;                   // no poll fd (network backend): refill on a timer
    bool tempInBuffer_ = false;                 // the temp scan element is enabled
    bool gyroInBuffer_ = false;                 // the anglvel scan elements are enabled
    std::chrono::nanoseconds refillLatency_{0}; // setRefillLatency(); 0: samplesPerRefill()

    UniqueFd epoll_;
    UniqueFd refillTimer_; // timer-paced only
    UniqueFd watchdog_;
    UniqueFd pendingEvent_;
    std::vector<Sample> pending_;
    size_t pendingPos_ = 0;
    bool pendingSignalled_ = false;

    // The rate measurement: timestamp steps of the current window.
    std::vector<int64_t> steps_;
    int64_t windowStartNs_ = 0;
    int64_t previousNs_ = 0;
    bool havePrevious_ = false;
    double reportedRateHz_ = 0; // what sampling_frequency said at start

    int64_t lastSampleMonoNs_ = 0;
    size_t drainedSinceEmpty_ = 0;
    int64_t lastRefillMonoNs_ = 0;
    bool overrunCounted_ = false;
};

} // namespace accel
