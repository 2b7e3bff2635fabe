// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "base/result.h"
#include "sensor/sample.h"

namespace accel {

// What the daemon knows about the device it reads.
struct SourceInfo {
    std::string device;       // IIO name, e.g. "mpu6050"
    std::string uri;          // libiio context URI, e.g. "local:"
    double scale = 0;         // in_accel_scale, m/s^2 per count
    double rateHz = 0;        // the rate the driver actually runs at
    bool buffered = false;    // true: triggered buffer; false: polled raw attributes
    std::string trigger;      // the trigger in use, e.g. "mpu6050-dev0"; empty when polled
    size_t bufferSamples = 0; // samples per libiio refill (buffered)
    bool temperature = false; // the device has a usable die temperature channel
    size_t kernelSamples = 0; // the kernel buffer's length, samples (buffered)
    bool gyro = false;        // samples carry the gyro (anglvel x, y, z)
    double gyroScale = 0;     // in_anglvel_scale, rad/s per count (when gyro)
    std::array<double, 9> mountMatrix{1, 0, 0, 0, 1, 0, 0, 0, 1}; // in_accel_mount_matrix
};

// Counters a source keeps so that gaps are visible, never silent.
struct SourceStats {
    uint64_t samples = 0;  // samples delivered
    uint64_t overruns = 0; // times the driver or our buffer lost data
    uint64_t gaps = 0;     // timestamp steps larger than 1.5 sample periods
    uint64_t readErrors = 0;
    uint64_t lostSamples = 0;   // estimated from the gaps (whole periods missing)
    uint64_t backwardSteps = 0; // timestamps that did not move forward (repeats)
};

/*
 * The one seam at the hardware.  Everything above it (wizard, fit, store,
 * socket) is pure code that tests drive with scripted samples.
 *
 * A source is pull-based: the event loop watches fd() and calls read() when
 * it is readable, so real and scripted sources run on the same loop and never
 * need a thread.
 */
class SampleSource {
public:
    virtual ~SampleSource() = default;

    // Start streaming at (about) rateHz; info().rateHz reports what the
    // driver chose.
    virtual Result<void> start(double rateHz) = 0;
    virtual void stop() = 0;

    // Becomes readable (POLLIN) when read() has samples to return.  Valid
    // between start() and stop().
    virtual int fd() const = 0;

    // The longest a sample may wait in the source before read() returns it
    // (a refill's worth of sample periods, rounded down, at least one);
    // 0: the source's own default.  May be called before start() or while
    // streaming; a source that cannot change it ignores it.  An error means
    // the source stopped (as from read()).  A duration, as the readings
    // socket grants it (StreamServer::refillLatency()): no layer between
    // them picks a unit of its own.
    virtual Result<void> setRefillLatency(std::chrono::nanoseconds latency) {
        (void)latency;
        return {};
    }

    // Returns up to out.size() samples, 0 when none are ready.  An error
    // means the device is gone or broken: the caller drops the source and
    // reopens it later.
    virtual Result<size_t> read(std::span<Sample> out) = 0;

    virtual const SourceInfo& info() const = 0;
    virtual SourceStats stats() const = 0;

    /*
     * The chip's accelerometer offset registers (in_accel_{x,y,z}_calibbias,
     * store/hardware_offsets.h), where the source has them: -ENOTSUP where
     * it does not.  Writes only before start() or after stop(): the driver
     * refuses them (EBUSY) while its buffer runs.
     */
    virtual Result<std::array<int32_t, 3>> readOffsetRegisters() {
        return fail(-ENOTSUP, "this source has no offset registers");
    }
    virtual Result<void> writeOffsetRegisters(const std::array<int32_t, 3>& /*registers*/) {
        return fail(-ENOTSUP, "this source has no offset registers");
    }
};

struct SourceConfig {
    std::string uri = "local:"; // "local:" or "ip:HOST"
    std::string device;         // IIO device name or id; empty = first inv_mpu6050-family device
    bool gyroscope = true;      // read the anglvel channels where the device has them
};

// The libiio implementation (sensor/iio_device.cpp): a buffered source where
// the device has a buffer, a polled one otherwise.  Fails with
// -ENODEV when no matching device exists.
Result<std::unique_ptr<SampleSource>> openIioSource(const SourceConfig& config);

} // namespace accel
