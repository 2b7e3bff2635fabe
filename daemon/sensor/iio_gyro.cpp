// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyroscope of an inv_mpu6050-family device (issue 24): its anglvel
 * channels and in_anglvel_scale.  The driver puts them in the one buffer
 * the accelerometer streams from, so only the process holding that buffer
 * can serve them; they are optional, and a device without them (or with a
 * scale that cannot be trusted) streams the accelerometer as it always has.
 */
#include <cmath>

#include <fmt/core.h>
#include <iio.h>

#include "base/log.h"
#include "base/number_format.h"
#include "sensor/iio_device.h"
#include "sensor/iio_text.h"

namespace accel {

namespace {

// The family's widest range, +-4000 deg/s in 16 bits, is 0.00213 rad/s per
// count: anything far above is no gyro scale (checked without a list).
constexpr double kMaxGyroScale = 0.01;

} // namespace

void IioDevice::findGyro(bool wanted) {
    gyro_ = {};
    info_.gyro = false;
    info_.gyroScale = 0;
    if (!wanted)
        return;
    std::array<iio_channel*, 3> found{};
    for (size_t i = 0; i < kGyroAxes.size(); ++i) {
        found[i] = iio_device_find_channel(dev_, kGyroAxes[i], false);
        if (!found[i])
            return; // no gyro, or not all of it: the accelerometer alone
    }
    gyro_ = found;
    readGyroScale();
}

void IioDevice::readGyroScale() {
    if (!gyro_[0])
        return;
    auto off = [this](const std::string& why) {
        log::warning("Device {}: {}; streaming without the gyro", info_.device, why);
        gyro_ = {};
        info_.gyro = false;
        info_.gyroScale = 0;
    };
    Result<std::string> text = readAttr(gyro_[0], "scale");
    if (!text)
        return off("cannot read in_anglvel_scale: " + text.error().message);
    std::optional<double> value = parseDouble(*text);
    if (!value || !(*value > 0) || !std::isfinite(*value))
        return off(fmt::format("invalid in_anglvel_scale '{}'", printableAttr(*text)));
    // Checked, not trusted, as in_accel_scale is: against the driver's list
    // where it has one, else against the family's widest range.
    if (Result<std::string> listed = readAttr(gyro_[0], "scale_available"); listed) {
        Result<std::vector<double>> available = parseIioScaleList(*listed);
        if (!available || !isListedScale(*value, *available))
            return off(fmt::format("in_anglvel_scale '{}' is not one of the driver's scales ('{}')",
                                   printableAttr(*text), printableAttr(*listed)));
    } else if (*value > kMaxGyroScale) {
        return off(fmt::format("in_anglvel_scale '{}' is above {} rad/s per count",
                               printableAttr(*text), kMaxGyroScale));
    }
    info_.gyro = true;
    info_.gyroScale = *value;
}

} // namespace accel
