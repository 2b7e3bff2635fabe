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
    if (gyro.axes)
        return validateGyroAxes(*gyro.axes);
    return {};
}

Result<void> validateGyroAxes(const GyroAxes& axes) {
    for (Eigen::Index i = 0; i < 3; ++i)
        if (!std::isfinite(axes.scale[i]) || std::abs(axes.scale[i] - 1) > kMaxGyroScaleError)
            return fail(-EINVAL, fmt::format("[gyro] scale {} is not within 1 +- {} (the "
                                             "datasheet allows 3 %)",
                                             axes.scale[i], kMaxGyroScaleError));
    for (Eigen::Index r = 0; r < 3; ++r)
        for (Eigen::Index c = 0; c < 3; ++c) {
            const double t = axes.misalignment(r, c);
            if (r == c ? t != 1 : !(std::abs(t) <= kMaxGyroMisalignment))
                return fail(-EINVAL,
                            r == c ? fmt::format("[gyro] misalignment.row{}: {} on the diagonal, "
                                                 "which must be 1",
                                                 r, t)
                                   : fmt::format("[gyro] misalignment.row{}: {} is not within "
                                                 "+-{} (the datasheet's cross-axis is 2 %)",
                                                 r, t, kMaxGyroMisalignment));
        }
    return {};
}

} // namespace accel
