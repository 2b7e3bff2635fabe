// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "base/result.h"
#include "base/unique_fd.h"
#include "sensor/iio_text.h"
#include "sensor/sample_source.h"
#include "sensor/timestamp_tracker.h"

// libiio's types, so that only the sensor's .cpp files include <iio.h>.
struct iio_channel;
struct iio_context;
struct iio_device;

namespace accel {

/*
 * The handle both libiio sources stand on: the context (owned, destroyed
 * with the handle), the inv_mpu6050-family device found in it, its accel
 * channels, and what is read from its attributes (name, scale, rate, mount
 * matrix).  Opening it never starts anything; a source does.
 */
class IioDevice {
public:
    static constexpr std::array<const char*, 3> kAxes = {"accel_x", "accel_y", "accel_z"};
    static constexpr std::array<const char*, 3> kGyroAxes = {"anglvel_x", "anglvel_y", "anglvel_z"};

    // Fails with -ENODEV when no matching device exists.
    static Result<std::unique_ptr<IioDevice>> open(const SourceConfig& config);
    ~IioDevice();
    IioDevice(const IioDevice&) = delete;
    IioDevice& operator=(const IioDevice&) = delete;

    iio_context* context() const { return ctx_.get(); }
    const iio_device* device() const { return dev_; }
    iio_channel* axis(size_t i) const { return accel_[i]; }
    // The timestamp scan element, or null (a source may drop it).
    iio_channel* timestamp() const { return timestamp_; }
    // True when the accel channels are scan elements (a triggered buffer).
    bool hasBuffer() const;
    // The die temperature channel ("temp"), or null: the device has none, or
    // its in_temp_offset/scale are unusable.  It is optional: a device
    // without it streams, with NaN temperatures.
    iio_channel* temperature() const { return temp_; }
    // The gyro's channels, or null: the device has none, the config turned
    // it off, or its in_anglvel_scale is unusable.  Optional as the
    // temperature is: the accelerometer streams without it.
    iio_channel* gyroAxis(size_t i) const { return gyro_[0] ? gyro_[i] : nullptr; }
    bool hasGyro() const { return gyro_[0] != nullptr; }
    // Reads in_anglvel_scale again into info().gyroScale; a scale that is
    // unusable turns the gyro off (with a warning), never the device.
    void readGyroScale();
    double temperatureC(int64_t raw) const { return tempConversion_.celsius(double(raw)); }
    // in_temp_raw read now, in degC; NaN when it cannot be read.
    double readTemperatureC() const;

    SourceInfo& info() { return info_; }
    const SourceInfo& info() const { return info_; }

    // Reads in_accel_scale again (it is writable, so it may have changed).
    Result<void> readScale();
    // Writes sampling_frequency and reads back what the driver chose into
    // info().rateHz.
    Result<void> setRate(double rateHz);
    // in_accel_{x,y,z}_calibbias: the offset registers, as integers.
    Result<std::array<int32_t, 3>> readCalibbias() const;
    Result<void> writeCalibbias(const std::array<int32_t, 3>& registers);
    // An attribute as text, of the device or of one of its channels.
    Result<std::string> readAttr(const iio_channel* channel, const char* attr) const;
    // Still there under the same name (an unbind leaves the handle stale).
    bool present() const;
    // A failed operation as an error: -ENODEV when the device went away.
    Error failure(int code, const std::string& what) const;

private:
    struct ContextDeleter {
        void operator()(iio_context* ctx) const;
    };

    IioDevice() = default;
    Result<void> readDeviceInfo();
    void findTemperature();
    void findGyro(bool wanted);

    std::unique_ptr<iio_context, ContextDeleter> ctx_;
    const iio_device* dev_ = nullptr;
    std::array<iio_channel*, 3> accel_{};
    iio_channel* timestamp_ = nullptr;
    iio_channel* temp_ = nullptr;
    std::array<iio_channel*, 3> gyro_{};
    TemperatureConversion tempConversion_;
    SourceInfo info_;
};

/*
 * What the buffered and the polled source share: the device handle, the
 * counters, and the timestamp watch on every delivered sample.
 */
class IioSource : public SampleSource {
public:
    const SourceInfo& info() const override { return device_->info(); }
    SourceStats stats() const override;
    Result<std::array<int32_t, 3>> readOffsetRegisters() override {
        return device_->readCalibbias();
    }
    Result<void> writeOffsetRegisters(const std::array<int32_t, 3>& registers) override {
        return device_->writeCalibbias(registers);
    }

protected:
    explicit IioSource(std::unique_ptr<IioDevice> device) : device_(std::move(device)) {}

    // readScale + setRate; the period follows the rate the driver chose.
    Result<void> prepare(double rateHz);
    void deliver(const Sample& sample, std::span<Sample> out, size_t& count);
    // device().failure(), counted as a read error.
    Error failure(int code, const std::string& what);

    IioDevice& device() { return *device_; }
    const IioDevice& device() const { return *device_; }

    std::unique_ptr<IioDevice> device_;
    SourceStats stats_;
    TimestampTracker tracker_;
    int64_t periodNs_ = 0;
};

// Helpers of the sources: clocks and timerfds.
namespace iio {
std::string errnoText(int code);
int64_t nowNs(int clock);
Result<UniqueFd> makeTimer(int64_t intervalNs);
// Expirations since the last call, 0 if none (the fds are non-blocking).
uint64_t timerExpirations(int fd);
} // namespace iio

} // namespace accel
