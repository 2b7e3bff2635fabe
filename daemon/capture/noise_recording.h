// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/result.h"
#include "base/units.h"
#include "capture/gyro_recording.h"
#include "capture/recording.h"
#include "fit/allan.h"

/*
 * The noise of a board at rest (issue 24, item 5): from a still recording,
 * the gyroscope's angle random walk and bias instability and the
 * accelerometer's velocity random walk and bias instability, per axis, from
 * their Allan deviations (fit/allan.h), beside the datasheet's figures.
 */
namespace accel {

// PS-MPU-6000A rev 3.4, 6.1 and 6.2, at 10 Hz and up.  Bias instability is
// not specified.
inline constexpr double kMpu6050GyroNoiseDensity = 0.005;   // deg/s/sqrt(Hz)
inline constexpr double kMpu6050AccelNoiseDensity = 400e-6; // g/sqrt(Hz)

struct NoiseOptions {
    // The accelerometer: m/s^2 per unit and the offset of unsigned data.
    // Unset: the offset detected (offset-binary rests near 32768) and the
    // scale chosen so that the rest reads `gravity`, which leaves the
    // sensor's own scale error (+-3 %) in the figures; said in a warning.
    std::optional<double> accelScale;
    std::optional<double> accelCountOffset;
    double gravity = kStandardGravity;
    GyroRecordingOptions gyro; // only the units, scale and offset are used
};

struct NoiseReport {
    double rateHz = 0;
    double recordingSeconds = 0;
    SampleRange still;     // the stretch measured: the longest rest
    double accelScale = 0; // m/s^2 per unit of the file
    double accelCountOffset = 0;
    std::array<fit::NoiseFigures, 3> accel{};             // m/s^2
    std::optional<std::array<fit::NoiseFigures, 3>> gyro; // rad/s
    std::optional<GyroScaling> gyroScaling;
    std::vector<std::string> warnings;
};

/*
 * The longest rest of `recording` (the whole of it when it is still
 * throughout; a warning when it is not) measured.  Fails when nothing in it
 * is still for 10 s: shorter says nothing of bias instability.
 */
Result<NoiseReport> noiseFromRecording(const Recording& recording, const NoiseOptions& options);

/*
 * In the datasheet's units: white noise as deg/sqrt(h) (and deg/s/sqrt(Hz))
 * for the gyro, m/s/sqrt(h) (and ug/sqrt(Hz)) for the accelerometer; bias
 * instability in deg/h and ug.
 */
nlohmann::json noiseReportToJson(const NoiseReport& report);

} // namespace accel
