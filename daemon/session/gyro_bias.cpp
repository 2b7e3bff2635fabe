// SPDX-License-Identifier: LGPL-2.1-or-later
#include "session/gyro_bias.h"

#include <cmath>

namespace accel {

std::optional<GyroCalibration> estimateGyroBias(std::span<const Vec3> poseMeansCounts,
                                                double gyroScale) {
    const size_t n = poseMeansCounts.size();
    if (n < kMinGyroPoses || n > kMaxGyroPoses || !(gyroScale > 0) || !std::isfinite(gyroScale))
        return std::nullopt;
    Vec3 mean = Vec3::Zero();
    for (const Vec3& m : poseMeansCounts)
        mean += m * gyroScale;
    mean /= double(n);
    Vec3 squares = Vec3::Zero();
    for (const Vec3& m : poseMeansCounts)
        squares += (m * gyroScale - mean).cwiseAbs2();
    GyroCalibration gyro;
    gyro.bias = mean;
    gyro.biasStderr = (squares / double(n - 1)).cwiseSqrt() / std::sqrt(double(n));
    gyro.poses = unsigned(n);
    if (!validateGyroCalibration(gyro))
        return std::nullopt; // a gyro that reads so is broken: no bias rather than that one
    return gyro;
}

std::optional<GyroCalibration> gyroBiasOf(const CalibrationWizard& wizard,
                                          const std::optional<SessionDevice>& device) {
    if (!device || !(device->gyroScale > 0))
        return std::nullopt;
    const std::vector<Vec3> means = wizard.gyroPoseMeans();
    // Every pose or none: a bias from some poses only would hide a gyro that
    // dropped out during the run.
    if (means.size() != wizard.capturedCount())
        return std::nullopt;
    return estimateGyroBias(means, device->gyroScale);
}

nlohmann::json gyroBiasToJson(const GyroCalibration& gyro) {
    auto triple = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    return {{"bias", triple(gyro.bias)},
            {"bias_stderr", triple(gyro.biasStderr)},
            {"poses", gyro.poses},
            {"units", "rad/s"}};
}

} // namespace accel
