// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/noise_recording.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "capture/calibrate.h"

namespace accel {
namespace {

constexpr double kMinStillSeconds = 10;
constexpr double kDegrees = 180 / std::numbers::pi;

// One axis of rows[still], converted by `convert`.
template <typename Convert>
Result<std::array<fit::NoiseFigures, 3>> figuresOf(const std::vector<std::array<double, 3>>& rows,
                                                   const SampleRange& still, double rateHz,
                                                   Convert convert) {
    std::array<fit::NoiseFigures, 3> out{};
    std::vector<double> axis(still.size());
    for (size_t a = 0; a < 3; ++a) {
        for (size_t i = still.begin; i < still.end; ++i)
            axis[i - still.begin] = convert(rows[i])(Eigen::Index(a));
        auto figures = fit::noiseFigures(axis, rateHz);
        if (!figures)
            return std::unexpected(figures.error());
        out[a] = *figures;
    }
    return out;
}

nlohmann::json axisJson(const fit::NoiseFigures& f, double whiteScale, double biasScale) {
    return {{"white_noise", f.whiteNoise * whiteScale},
            {"bias_instability", f.biasInstability * biasScale},
            {"bias_instability_tau_s", f.biasInstabilityTau},
            {"bias_instability_bound", f.floorAtLongestTau}};
}

} // namespace

Result<NoiseReport> noiseFromRecording(const Recording& recording, const NoiseOptions& options) {
    if (recording.counts.empty() || !(recording.rateHz > 0))
        return fail(ErrorKind::InvalidArgs, "an empty recording");
    NoiseReport report;
    report.rateHz = recording.rateHz;
    report.recordingSeconds = double(recording.counts.size()) / recording.rateHz;

    const std::vector<SampleRange> rests =
        findStillIntervals(recording.counts, recording.rateHz, intervalOptionsFor(recording));
    const auto longest = std::max_element(
        rests.begin(), rests.end(),
        [](const SampleRange& a, const SampleRange& b) { return a.size() < b.size(); });
    if (longest == rests.end() || double(longest->size()) / recording.rateHz < kMinStillSeconds)
        return fail(
            ErrorKind::Rejected,
            fmt::format("no rest of {:.0f} s or more in the recording: noise figures "
                        "need the board still (the longest rest: {:.1f} s)",
                        kMinStillSeconds,
                        longest == rests.end() ? 0.0 : double(longest->size()) / recording.rateHz));
    report.still = *longest;
    const double stillSeconds = double(report.still.size()) / recording.rateHz;
    if (stillSeconds < 0.9 * report.recordingSeconds)
        report.warnings.push_back(fmt::format("measured the longest rest, {:.1f}-{:.1f} s of "
                                              "{:.1f} s: the board moved in the rest",
                                              double(report.still.begin) / recording.rateHz,
                                              double(report.still.end) / recording.rateHz,
                                              report.recordingSeconds));

    // The accelerometer's scale: stated, or what makes the rest read g.
    Vec3 mean = Vec3::Zero();
    for (size_t i = report.still.begin; i < report.still.end; ++i)
        mean += Vec3(recording.counts[i][0], recording.counts[i][1], recording.counts[i][2]);
    mean /= double(report.still.size());
    report.accelCountOffset =
        options.accelCountOffset.value_or(looksOffsetBinary(std::span(&mean, 1)) ? 32768 : 0);
    const double level = (mean - Vec3::Constant(report.accelCountOffset)).norm();
    if (options.accelScale) {
        report.accelScale = *options.accelScale;
    } else {
        if (!(level > 0))
            return fail(ErrorKind::Rejected, "the accelerometer reads zero at rest");
        report.accelScale = options.gravity / level;
        report.warnings.push_back(fmt::format(
            "the accelerometer's values were scaled so that the rest reads g ({:.6g} m/s^2 per "
            "unit{}); pass --scale to say",
            report.accelScale, report.accelCountOffset != 0 ? ", offset 32768" : ""));
    }
    const double offset = report.accelCountOffset, scale = report.accelScale;
    auto accel = figuresOf(recording.counts, report.still, recording.rateHz,
                           [&](const std::array<double, 3>& v) -> Vec3 {
                               return (Vec3(v[0], v[1], v[2]) - Vec3::Constant(offset)) * scale;
                           });
    if (!accel)
        return fail(accel.error(), "the accelerometer");
    report.accel = *accel;

    if (!recording.gyro.empty()) {
        auto scaling = gyroScalingOf(recording, std::span(&report.still, 1), options.gyro);
        if (!scaling)
            return std::unexpected(scaling.error());
        report.gyroScaling = *scaling;
        auto gyro = figuresOf(recording.gyro, report.still, recording.rateHz,
                              [&](const std::array<double, 3>& v) -> Vec3 {
                                  return report.gyroScaling->toRadians(v);
                              });
        if (!gyro)
            return fail(gyro.error(), "the gyroscope");
        report.gyro = *gyro;
    }
    return report;
}

nlohmann::json noiseReportToJson(const NoiseReport& r) {
    // Accelerometer: N in m/s/sqrt(s) is m/s/sqrt(h) / 60; ug/sqrt(Hz) = N / g 1e6.
    nlohmann::json accel = nlohmann::json::array();
    for (const fit::NoiseFigures& f : r.accel) {
        nlohmann::json axis = axisJson(f, 60, 1e6 / kStandardGravity);
        axis["white_noise_ug_per_sqrt_hz"] = f.whiteNoise / kStandardGravity * 1e6;
        accel.push_back(axis);
    }
    nlohmann::json out{
        {"rate_hz", r.rateHz},
        {"recording_s", r.recordingSeconds},
        {"still_s", {double(r.still.begin) / r.rateHz, double(r.still.end) / r.rateHz}},
        {"accel_scale", r.accelScale},
        {"accel_count_offset", r.accelCountOffset},
        {"accel",
         {{"units", {{"white_noise", "m/s/sqrt(h)"}, {"bias_instability", "ug"}}},
          {"axes", accel},
          {"datasheet_ug_per_sqrt_hz", kMpu6050AccelNoiseDensity * 1e6},
          {"datasheet_white_noise", kMpu6050AccelNoiseDensity * kStandardGravity * 60}}},
        {"warnings", r.warnings},
    };
    if (r.gyro) {
        // Gyro: N in rad/sqrt(s); deg/sqrt(h) = N deg 60, deg/s/sqrt(Hz) = N deg.
        nlohmann::json axes = nlohmann::json::array();
        for (const fit::NoiseFigures& f : *r.gyro) {
            nlohmann::json axis = axisJson(f, kDegrees * 60, kDegrees * 3600);
            axis["white_noise_deg_s_per_sqrt_hz"] = f.whiteNoise * kDegrees;
            axes.push_back(axis);
        }
        out["gyro"] = {
            {"units", {{"white_noise", "deg/sqrt(h)"}, {"bias_instability", "deg/h"}}},
            {"axes", axes},
            {"file_units", gyroUnitsName(r.gyroScaling->units)},
            {"datasheet_deg_s_per_sqrt_hz", kMpu6050GyroNoiseDensity},
            {"datasheet_white_noise", kMpu6050GyroNoiseDensity * 60},
            {"warnings", r.gyroScaling->warnings},
        };
    }
    return out;
}

} // namespace accel
