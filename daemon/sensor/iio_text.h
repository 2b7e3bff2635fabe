// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <string_view>

#include "base/result.h"

/*
 * Parsers for the text of IIO sysfs attributes.  Pure, so that malformed
 * values from a broken driver or tree are tested without a device.
 */
namespace accel {

// in_accel_scale: a positive, finite number ("0.000598").
Result<double> parseIioScale(std::string_view text);

// sampling_frequency as read back: a positive, finite number ("50", "333").
Result<double> parseIioFrequency(std::string_view text);

// in_accel_mount_matrix: "a, b, c; d, e, f; g, h, i", row-major.
Result<std::array<double, 9>> parseMountMatrix(std::string_view text);

// The N in "iio:deviceN", for the driver's "<name>-devN" trigger.
Result<unsigned> iioDeviceNumber(std::string_view id);

} // namespace accel
