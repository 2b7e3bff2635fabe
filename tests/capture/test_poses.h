// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "capture/capture.h"
#include "capture/pose_design.h"
#include "sensor/sample.h"
#include "support/simulated_mpu6050.h"

namespace accel::test {

// The pose as the wizard keeps it: the counts and their mean temperature.
inline RawPose rawPose(const std::string& label, const std::vector<Sample>& samples) {
    RawPose pose{label, {}};
    double temperature = 0;
    for (const Sample& s : samples) {
        pose.counts.push_back({double(s.counts[0]), double(s.counts[1]), double(s.counts[2])});
        temperature += s.temperatureC;
    }
    if (!samples.empty() && std::isfinite(temperature))
        pose.temperatureC = temperature / double(samples.size());
    return pose;
}

// A hand letting go of the board: large, decaying wobble on every axis.
inline void addSettling(std::vector<Sample>& samples, size_t count, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> wobble(0, 3000);
    for (size_t i = 0; i < count && i < samples.size(); ++i) {
        const double decay = 1.0 - static_cast<double>(i) / static_cast<double>(count);
        for (int a = 0; a < 3; ++a)
            samples[i].counts[a] = static_cast<int16_t>(
                std::clamp(samples[i].counts[a] + wobble(rng) * decay, -32000.0, 32000.0));
    }
}

// A capture of the product's pose design on the simulated sensor.
inline Capture simulatedCapture(SimulatedMpu6050& sensor, unsigned poses, double seconds,
                                bool settling = false) {
    Capture capture;
    capture.scale = sensor.options().scale;
    capture.gravity = sensor.options().gravity;
    capture.rateHz = sensor.options().rateHz;
    capture.device = "mpu6050";
    uint64_t seed = 7;
    for (const PoseSpec& spec : poseDesign(poses)) {
        auto samples = sensor.pose(spec.direction, seconds);
        if (settling)
            addSettling(samples, static_cast<size_t>(sensor.options().rateHz * 0.8), seed++);
        capture.poses.push_back(rawPose(spec.label, samples));
    }
    return capture;
}

} // namespace accel::test
