// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/gyro_calibration.h"

#include <cerrno>
#include <cmath>

#include <fmt/core.h>

namespace accel {

Result<void> validateGyroCalibration(const GyroCalibration& gyro) {
    for (Eigen::Index i = 0; i < 3; ++i) {
        if (!std::isfinite(gyro.bias[i]) || std::abs(gyro.bias[i]) > kMaxGyroBias)
            return fail(-EINVAL, fmt::format("[gyro] bias {} rad/s is not within +-{} rad/s",
                                             gyro.bias[i], kMaxGyroBias));
        if (!std::isfinite(gyro.biasStderr[i]) || gyro.biasStderr[i] < 0 ||
            gyro.biasStderr[i] > kMaxGyroBias)
            return fail(-EINVAL, fmt::format("[gyro] bias_stderr {} rad/s is not within 0..{}",
                                             gyro.biasStderr[i], kMaxGyroBias));
    }
    if (gyro.poses < kMinGyroPoses || gyro.poses > kMaxGyroPoses)
        return fail(-EINVAL, fmt::format("[gyro] poses {} is not within {}..{}", gyro.poses,
                                         kMinGyroPoses, kMaxGyroPoses));
    return {};
}

} // namespace accel
