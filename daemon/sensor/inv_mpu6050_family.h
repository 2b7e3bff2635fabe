// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>
#include <string_view>

namespace accel {

/*
 * IIO device names the kernel's inv_mpu6050 driver registers (its
 * i2c_device_id/of_device_id tables).  They share the accel channels, the
 * scale table and the "<name>-dev<N>" trigger, so the daemon serves any of
 * them when no device is configured.
 */
std::span<const std::string_view> invMpu6050Family();

bool isInvMpu6050Family(std::string_view iioName);

} // namespace accel
