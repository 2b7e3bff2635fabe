// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/inv_mpu6050_family.h"

#include <algorithm>
#include <array>

namespace accel {

namespace {

// inv_mpu_i2c.c and inv_mpu_spi.c (mpu6000 is SPI only), Linux 6.x.
constexpr std::array<std::string_view, 16> kFamily = {
    "mpu6050",  "mpu6000",   "mpu6500",  "mpu6515",  "mpu6880",  "mpu9150",  "mpu9250",  "mpu9255",
    "icm20608", "icm20608d", "icm20609", "icm20689", "icm20600", "icm20602", "icm20690", "iam20680",
};

} // namespace

std::span<const std::string_view> invMpu6050Family() {
    return kFamily;
}

bool isInvMpu6050Family(std::string_view iioName) {
    return std::find(kFamily.begin(), kFamily.end(), iioName) != kFamily.end();
}

} // namespace accel
