// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "sensor/inv_mpu6050_family.h"

namespace accel {
namespace {

TEST(InvMpu6050Family, KnowsTheDriversNames) {
    for (const char* name :
         {"mpu6050", "mpu6000", "mpu6500", "mpu6515", "mpu6880", "mpu9150", "mpu9250", "mpu9255",
          "icm20608", "icm20609", "icm20689", "icm20600", "icm20602", "icm20690", "iam20680"})
        EXPECT_TRUE(isInvMpu6050Family(name)) << name;
}

TEST(InvMpu6050Family, RejectsOthers) {
    for (const char* name : {"", "MPU6050", "mpu6050-dev0", "bmi160", "adxl345", "mpu"})
        EXPECT_FALSE(isInvMpu6050Family(name)) << name;
}

} // namespace
} // namespace accel
