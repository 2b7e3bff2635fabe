// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"

/*
 * Parsers for the text of IIO sysfs attributes.  Pure, so that malformed
 * values from a broken driver or tree are tested without a device.
 */
namespace accel {

// in_accel_scale: a positive, finite number ("0.000598").
Result<double> parseIioScale(std::string_view text);

// in_accel_scale_available: the driver's scales, space-separated
// ("0.000598 0.001196 0.002392 0.004785").  At most 32 of them.
Result<std::vector<double>> parseIioScaleList(std::string_view text);

// Whether `scale` is one of `available`, to the 1e-6 relative precision
// the driver prints them with.
bool isListedScale(double scale, std::span<const double> available);

// An attribute's text fit for a log line: at most 64 bytes, anything but
// printable ASCII as \xNN, so that a broken driver cannot forge log lines.
std::string printableAttr(std::string_view text);

// sampling_frequency as read back: a positive, finite number ("50", "333").
Result<double> parseIioFrequency(std::string_view text);

// in_accel_mount_matrix: "a, b, c; d, e, f; g, h, i", row-major.
Result<std::array<double, 9>> parseMountMatrix(std::string_view text);

/*
 * The driver's conversion of a temperature count to milli-degrees C,
 * (raw + in_temp_offset) x in_temp_scale (inv_mpu6050: 12420 and 2.941176).
 * Bounded so that a broken tree cannot make any raw value read as a
 * temperature: |offset| <= 1e6 counts, 0 < scale <= 1e4 m degC per count.
 */
struct TemperatureConversion {
    double offset = 0;
    double scaleMilli = 1; // the IIO ABI's default: raw in m degC
    double celsius(double raw) const { return (raw + offset) * scaleMilli / 1000; }
};
Result<double> parseIioTemperatureOffset(std::string_view text);
Result<double> parseIioTemperatureScale(std::string_view text);

// The N in "iio:deviceN", for the driver's "<name>-devN" trigger.
Result<unsigned> iioDeviceNumber(std::string_view id);

} // namespace accel
