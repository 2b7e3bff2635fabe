// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wizard/gyro_pose.h"

#include "wizard/calibration_wizard.h"

namespace accel {

std::optional<Vec3> meanGyroCounts(std::span<const Sample> samples) {
    if (samples.empty())
        return std::nullopt;
    Vec3 sum = Vec3::Zero();
    for (const Sample& s : samples) {
        if (!s.gyroCounts)
            return std::nullopt;
        sum += Vec3((*s.gyroCounts)[0], (*s.gyroCounts)[1], (*s.gyroCounts)[2]);
    }
    return Vec3(sum / double(samples.size()));
}

// Here rather than in calibration_wizard.cpp: the gyro is this file's concern.
std::vector<Vec3> CalibrationWizard::gyroPoseMeans() const {
    std::vector<Vec3> means;
    for (const std::optional<CapturedPose>& pose : captured_)
        if (pose && pose->gyroMean)
            means.push_back(*pose->gyroMean);
    return means;
}

} // namespace accel
