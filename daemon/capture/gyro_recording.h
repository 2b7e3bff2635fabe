// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/result.h"
#include "capture/recording.h"
#include "capture/still_detector.h"
#include "fit/gyro_fit.h"
#include "fit/model.h"

/*
 * The gyroscope's calibration from a recording with gyro columns (issue 24,
 * items 3 and 4, offline): its bias from the rests, then its scale and
 * misalignment from the moves between them, the accelerometer calibrated
 * from the same recording as the reference (fit/gyro_fit.h).
 */
namespace accel {

enum class GyroUnits { RadiansPerSecond, DegreesPerSecond, Counts };
const char* gyroUnitsName(GyroUnits units); // "rad/s", "deg/s", "counts"
std::optional<GyroUnits> parseGyroUnits(std::string_view name);

// The MPU6050 at its power-on range, +-250 deg/s: 131 counts per deg/s.
inline constexpr double kMpu6050GyroScale250 = 1.3323124e-4; // rad/s per count

struct GyroRecordingOptions {
    // Unset: guessed from the values and said in a warning (see
    // gyroRecordingUnits()).
    std::optional<GyroUnits> units;
    std::optional<double> scale;       // rad/s per count (counts only)
    std::optional<double> countOffset; // counts (offset-binary files)
    fit::GyroFitOptions fit;
};

// What a file's gyro values are, and how they become rad/s.
struct GyroScaling {
    GyroUnits units = GyroUnits::RadiansPerSecond;
    double scale = 1;                  // rad/s per unit of the file
    double countOffset = 0;            // subtracted before the scale
    std::vector<std::string> warnings; // what was guessed, said

    Vec3 toRadians(const Vec3& v) const { return (v - Vec3::Constant(countOffset)) * scale; }
    Vec3 toRadians(const std::array<double, 3>& v) const {
        return toRadians(Vec3(v[0], v[1], v[2]));
    }
};

/*
 * The units as options state them, else guessed (and said in a warning):
 * whole numbers are a chip's counts; otherwise by the fastest rate, since a
 * hand turns a board at 1-5 rad/s, 50-300 deg/s, and an MPU6050 at
 * +-250 deg/s reads that as 6 000-32 767 counts.  Values that rest near
 * 32 768 are offset-binary counts, whose scale only the user knows.
 */
Result<GyroScaling> gyroScalingOf(const Recording& recording, std::span<const SampleRange> rests,
                                  const GyroRecordingOptions& options);

struct GyroRecordingResult {
    GyroScaling scaling;
    Vec3 bias = Vec3::Zero();       // rad/s, the mean over the rests
    Vec3 biasStderr = Vec3::Zero(); // rad/s, from the spread between rests
    size_t rests = 0;
    fit::GyroFit fit;
    std::optional<fit::GyroHeldOut> heldOut; // when there are enough moves to split
    /*
     * Whether T and K are worth applying: determined, and on the moves each
     * half of the fit did not see they turn gravity closer to where the
     * accelerometer found it than the gyro does uncorrected.  When not,
     * `verdict` says why and only the bias applies.
     */
    bool scaleApplies = false;
    std::string verdict;
};

// The result as calib-wizard fit --json prints it ("gyro": {...}).
nlohmann::json gyroResultToJson(const GyroRecordingResult& result);

/*
 * The scale and misalignment part of it (moves, rotation_deg, scale,
 * misalignment, their stderrs, determined, undetermined, rms_error_deg,
 * held_out, scale_applies, verdict, ...): the same names in the live
 * nine-pose run's report (session/gyro_scale.h), so that one reader
 * (calib-wizard's gyro summary) serves both.
 */
nlohmann::json gyroFitToJson(const fit::GyroFit& fit,
                             const std::optional<fit::GyroHeldOut>& heldOut, bool scaleApplies,
                             const std::string& verdict);

/*
 * `intervals` are the recording's rests (findStillIntervals()); `accel`
 * turns a raw accelerometer row into the calibrated reading whose direction
 * is gravity's, e.g. S ((v - offset) scale - O).  The moves are what lies
 * between consecutive rests.
 */
Result<GyroRecordingResult>
calibrateGyroFromRecording(const Recording& recording, const std::vector<SampleRange>& intervals,
                           const std::function<Vec3(const Vec3&)>& accel,
                           const GyroRecordingOptions& options);

} // namespace accel
