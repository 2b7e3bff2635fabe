// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/iio_device.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>

#include <fmt/core.h>
#include <iio.h>
#include <sys/timerfd.h>

#include "base/log.h"
#include "base/number_format.h"
#include "sensor/iio_buffered_source.h"
#include "sensor/iio_polled_source.h"
#include "sensor/iio_text.h"
#include "sensor/inv_mpu6050_family.h"

namespace accel {

namespace {

constexpr double kMinRateHz = 4; // the driver's sampling_frequency range
constexpr double kMaxRateHz = 1000;
// The widest range of the family, +-16 g in 16 bits, is 0.004785 m/s^2 per
// count: anything far above is no accelerometer scale.
constexpr double kMaxScale = 0.01;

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

namespace iio {

std::string errnoText(int code) {
    char buf[256];
    iio_strerror(code < 0 ? -code : code, buf, sizeof(buf));
    return buf;
}

int64_t nowNs(int clock) {
    timespec ts{};
    clock_gettime(clockid_t(clock), &ts);
    return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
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

uint64_t timerExpirations(int fd) {
    uint64_t n = 0;
    if (::read(fd, &n, sizeof(n)) != sizeof(n))
        return 0;
    return n;
}

} // namespace iio

void IioDevice::ContextDeleter::operator()(iio_context* ctx) const {
    iio_context_destroy(ctx);
}

IioDevice::~IioDevice() = default;

Result<std::unique_ptr<IioDevice>> IioDevice::open(const SourceConfig& config) {
    std::string uri = config.uri.empty() ? "local:" : config.uri;
    std::unique_ptr<IioDevice> self(new IioDevice());
    self->info_.uri = uri;

    errno = 0;
    self->ctx_.reset(iio_create_context_from_uri(uri.c_str()));
    if (!self->ctx_) {
        int err = errno ? errno : EIO;
        // No /sys/bus/iio at all: the iio core or the driver is not loaded.
        int code = err == ENOENT ? -ENODEV : -err;
        return fail(
            code, fmt::format("Failed to create the IIO context {}: {}", uri, iio::errnoText(err)));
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
    self->findGyro(config.gyroscope);
    return self;
}

Result<void> IioDevice::readDeviceInfo() {
    for (size_t i = 0; i < kAxes.size(); ++i) {
        accel_[i] = iio_device_find_channel(dev_, kAxes[i], false);
        if (!accel_[i])
            return fail(-ENOTSUP, fmt::format("Device {} has no {} channel (malformed device?)",
                                              info_.device, kAxes[i]));
    }
    timestamp_ = iio_device_find_channel(dev_, "timestamp", false);
    if (timestamp_ && !iio_channel_is_scan_element(timestamp_))
        timestamp_ = nullptr;

    if (Result<void> r = readScale(); !r)
        return r;
    findTemperature();

    // The mount matrix is optional and only informative: a bad one is
    // reported but does not stop the sensor from streaming.
    if (Result<std::string> text = readAttr(accel_[0], "mount_matrix"); text) {
        if (Result<std::array<double, 9>> m = parseMountMatrix(*text); m)
            info_.mountMatrix = *m;
        else
            log::warning("Device {}: {}; assuming identity", info_.device, m.error().message);
    }
    return {};
}

void IioDevice::findTemperature() {
    temp_ = nullptr;
    info_.temperature = false;
    iio_channel* chn = iio_device_find_channel(dev_, "temp", false);
    if (!chn)
        return;
    // Both attributes are optional in the IIO ABI (raw is then m degC);
    // present but malformed means a broken driver: no temperature at all
    // rather than a wrong one.
    TemperatureConversion conversion;
    struct Attribute {
        const char* name;
        Result<double> (*parse)(std::string_view);
        double* value;
    };
    for (const Attribute& a :
         {Attribute{"offset", parseIioTemperatureOffset, &conversion.offset},
          Attribute{"scale", parseIioTemperatureScale, &conversion.scaleMilli}}) {
        Result<std::string> text = readAttr(chn, a.name);
        if (!text)
            continue;
        Result<double> v = a.parse(*text);
        if (!v) {
            log::warning("Device {}: {}; no temperature", info_.device, v.error().message);
            return;
        }
        *a.value = *v;
    }
    temp_ = chn;
    tempConversion_ = conversion;
    info_.temperature = true;
}

double IioDevice::readTemperatureC() const {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    if (!temp_)
        return kNaN;
    Result<std::string> text = readAttr(temp_, "raw");
    if (!text)
        return kNaN;
    std::optional<long long> raw = parseInteger(*text);
    if (!raw || *raw < INT16_MIN || *raw > INT16_MAX)
        return kNaN; // TEMP_OUT is 16 bits: anything else is garbage
    return temperatureC(*raw);
}

bool IioDevice::hasBuffer() const {
    return iio_channel_is_scan_element(accel_[0]);
}

Result<std::string> IioDevice::readAttr(const iio_channel* chn, const char* attr) const {
    // libiio has already dropped the trailing newline.
    char buf[512];
    ssize_t n = chn ? iio_channel_attr_read(chn, attr, buf, sizeof(buf))
                    : iio_device_attr_read(dev_, attr, buf, sizeof(buf));
    if (n < 0)
        return fail(int(n), iio::errnoText(int(n)));
    return std::string(buf);
}

Result<void> IioDevice::readScale() {
    Result<std::string> text = readAttr(accel_[0], "scale");
    if (!text)
        return std::unexpected(failure(text.error().code, "read in_accel_scale"));
    Result<double> value = parseIioScale(*text);
    if (!value)
        return fail(value.error(), fmt::format("Device {}", info_.device));
    // Checked, not trusted: every reading is counts x scale, so a scale the
    // driver cannot have (1e308 from a broken driver or a tampered tree)
    // would stream garbage and void the calibration.  The driver lists what
    // it can do; without that list, the family's widest range bounds it.
    if (Result<std::string> listed = readAttr(accel_[0], "scale_available"); listed) {
        Result<std::vector<double>> available = parseIioScaleList(*listed);
        if (!available)
            return fail(available.error(), fmt::format("Device {}", info_.device));
        if (!isListedScale(*value, *available))
            return fail(-ERANGE,
                        fmt::format("Device {}: in_accel_scale '{}' is not one of the "
                                    "driver's scales ({}); refusing to stream with it",
                                    info_.device, printableAttr(*text), printableAttr(*listed)));
    } else if (*value > kMaxScale) {
        return fail(-ERANGE, fmt::format("Device {}: in_accel_scale '{}' is above {} m/s^2 per "
                                         "count; refusing to stream with it",
                                         info_.device, printableAttr(*text), kMaxScale));
    }
    info_.scale = *value;
    return {};
}

Result<void> IioDevice::setRate(double rateHz) {
    if (!std::isfinite(rateHz) || rateHz < kMinRateHz || rateHz > kMaxRateHz)
        return fail(-EINVAL, fmt::format("Sampling rate {} Hz is outside the driver's {}-{} Hz",
                                         rateHz, kMinRateHz, kMaxRateHz));
    int r = iio_device_attr_write_longlong(dev_, "sampling_frequency", std::lround(rateHz));
    if (r < 0)
        return std::unexpected(failure(r, fmt::format("set sampling_frequency to {} Hz", rateHz)));
    // The driver rounds to 1 kHz / (divider + 1): report what it chose.
    Result<std::string> text = readAttr(nullptr, "sampling_frequency");
    if (!text)
        return std::unexpected(failure(text.error().code, "read sampling_frequency"));
    Result<double> chosen = parseIioFrequency(*text);
    if (!chosen)
        return fail(chosen.error(), fmt::format("Device {}", info_.device));
    info_.rateHz = *chosen;
    return {};
}

Result<std::array<int32_t, 3>> IioDevice::readCalibbias() const {
    std::array<int32_t, 3> registers{};
    for (size_t i = 0; i < kAxes.size(); ++i) {
        Result<std::string> text = readAttr(accel_[i], "calibbias");
        if (!text)
            return std::unexpected(
                failure(text.error().code, fmt::format("read in_{}_calibbias", kAxes[i])));
        // The driver prints the int16 register pair as a decimal integer.
        std::optional<long long> value = parseInteger(*text);
        if (!value || *value < INT16_MIN || *value > INT16_MAX)
            return fail(-ERANGE, fmt::format("Device {}: in_{}_calibbias '{}' is not an int16 "
                                             "register value",
                                             info_.device, kAxes[i], printableAttr(*text)));
        registers[i] = int32_t(*value);
    }
    return registers;
}

Result<void> IioDevice::writeCalibbias(const std::array<int32_t, 3>& registers) {
    for (size_t i = 0; i < kAxes.size(); ++i) {
        if (registers[i] < INT16_MIN || registers[i] > INT16_MAX)
            return fail(-ERANGE,
                        fmt::format("Offset register value {} is out of int16", registers[i]));
        int r = iio_channel_attr_write_longlong(accel_[i], "calibbias", registers[i]);
        if (r < 0)
            return std::unexpected(
                failure(r, fmt::format("write {} to in_{}_calibbias", registers[i], kAxes[i])));
    }
    return {};
}

bool IioDevice::present() const {
    Result<std::string> name = readAttr(nullptr, "name");
    return name && *name == info_.device;
}

Error IioDevice::failure(int code, const std::string& what) const {
    if (!present())
        return Error{-ENODEV, fmt::format("Device {} ({}) went away", info_.device, info_.uri)};
    return Error{code,
                 fmt::format("Failed to {} on {}: {}", what, info_.device, iio::errnoText(code))};
}

SourceStats IioSource::stats() const {
    SourceStats s = stats_;
    s.gaps = tracker_.gaps();
    s.lostSamples = tracker_.lostSamples();
    s.backwardSteps = tracker_.backwardSteps();
    return s;
}

Result<void> IioSource::prepare(double rateHz) {
    if (Result<void> r = device_->readScale(); !r)
        return r;
    device_->readGyroScale(); // writable too; an unusable one turns the gyro off
    if (Result<void> r = device_->setRate(rateHz); !r)
        return r;
    periodNs_ = std::llround(1e9 / device_->info().rateHz);
    tracker_.setPeriod(periodNs_);
    tracker_.restart();
    return {};
}

void IioSource::deliver(const Sample& sample, std::span<Sample> out, size_t& count) {
    tracker_.observe(sample.timestampNs);
    ++stats_.samples;
    out[count++] = sample;
}

Error IioSource::failure(int code, const std::string& what) {
    ++stats_.readErrors;
    return device_->failure(code, what);
}

Result<std::unique_ptr<SampleSource>> openIioSource(const SourceConfig& config) {
    Result<std::unique_ptr<IioDevice>> device = IioDevice::open(config);
    if (!device)
        return std::unexpected(device.error());
    // The driver refuses raw sysfs reads while its buffer runs, so the
    // buffer is the way wherever it exists; raw polling only without one.
    if ((*device)->hasBuffer())
        return std::unique_ptr<SampleSource>(new IioBufferedSource(std::move(*device)));
    return std::unique_ptr<SampleSource>(new IioPolledSource(std::move(*device)));
}

} // namespace accel
