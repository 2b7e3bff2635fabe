// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"

namespace accel {

/*
 * The raw data of one static pose: counts exactly as the driver delivered
 * them (x, y, z).  Doubles so that a capture file with garbage in it can be
 * represented and screened (NaN, out of int16) rather than refused whole.
 */
struct RawPose {
    std::string label;
    std::vector<std::array<double, 3>> counts;
};

/*
 * A calibration capture: the input of an offline fit and what the wizard
 * exports.  `scale` is in_accel_scale (m/s^2 per count); `gravity` the
 * local g the capture was made under, when known.
 */
struct Capture {
    double scale = 0;
    std::optional<double> gravity;
    double rateHz = 0;
    std::string device;
    std::vector<RawPose> poses;
    // True when the poses were cut out of a continuous recording
    // automatically (so repeated orientations are expected, not mistakes).
    bool fromRecording = false;
};

inline constexpr std::string_view kCaptureFormat = "accelcal-capture/1";

/*
 * The `accelcal-capture/1` JSON document (DESIGN.md):
 *   {"format": "accelcal-capture/1", "scale": 0.000598, "g": 9.7915,
 *    "rate_hz": 50, "device": "mpu6050",
 *    "poses": [{"label": "+Z up", "samples": [[x, y, z], ...]}, ...]}
 * "g", "rate_hz", "device" and "label" are optional.  Structural errors
 * (bad JSON, wrong format tag, a sample that is not three entries) fail with
 * -EINVAL and say where; a sample entry that is not a number (a string,
 * null, NaN written as a string) is kept as NaN for the screening to count
 * and drop.
 */
Result<Capture> parseCaptureJson(std::string_view text);
std::string formatCaptureJson(const Capture& capture);

/*
 * Loads a capture file: `accelcal-capture/1` JSON, or a continuous
 * recording (see recording.h: CSV of raw counts with a rate, or imu_tk's
 * whitespace-separated "t ax ay az" text) whose still intervals become the
 * poses.  `scale` is used for recordings, which do not carry one (0: the
 * MPU6050's +-2 g value, 9.80665 / 16384).
 */
Result<Capture> loadCaptureFile(const std::string& path, double scale = 0);

// in_accel_scale of the MPU6050 at +-2 g, as the datasheet gives it (16384 LSB/g).
inline constexpr double kMpu6050Scale2g = 9.80665 / 16384.0;

} // namespace accel
