// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wizard/gyro_pose.h"

#include <algorithm>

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

std::optional<Vec3> meanStillGyroCounts(std::span<const Sample> samples, int64_t edgeNs) {
    if (samples.empty())
        return std::nullopt;
    const int64_t first = samples.front().timestampNs, last = samples.back().timestampNs;
    const int64_t edge = std::min(edgeNs, (last - first) / 4);
    size_t begin = 0, end = samples.size();
    while (begin < end && samples[begin].timestampNs < first + edge)
        ++begin;
    while (end > begin && samples[end - 1].timestampNs > last - edge)
        --end;
    // Every sample must have the gyro, the edges too (a partial pose is no mean).
    if (!meanGyroCounts(samples))
        return std::nullopt;
    return meanGyroCounts(samples.subspan(begin, end - begin));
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
