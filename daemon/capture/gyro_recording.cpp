// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/gyro_recording.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "base/enum_names.h"

namespace accel {
namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180;

Vec3 toVec3(const std::array<double, 3>& v) {
    return Vec3(v[0], v[1], v[2]);
}

Vec3 meanOf(const std::vector<std::array<double, 3>>& rows, const SampleRange& range) {
    Vec3 sum = Vec3::Zero();
    for (size_t i = range.begin; i < range.end; ++i)
        sum += toVec3(rows[i]);
    return sum / double(range.size());
}

} // namespace

Result<GyroScaling> gyroScalingOf(const Recording& recording, std::span<const SampleRange> rests,
                                  const GyroRecordingOptions& options) {
    if (recording.gyro.empty())
        return fail(ErrorKind::InvalidArgs,
                    "the recording has no gyroscope columns (gx, gy, gz, or a gyro file)");
    GyroScaling out;
    double restLevel = 0;
    for (const SampleRange& rest : rests)
        restLevel = std::max(restLevel, meanOf(recording.gyro, rest).cwiseAbs().maxCoeff());
    double fastest = 0;
    // A chip's raw counts are whole numbers; rates in deg/s or rad/s are
    // not, even at rest, where the fastest rate says nothing.
    bool whole = true;
    for (const auto& row : recording.gyro) {
        fastest = std::max(fastest, toVec3(row).cwiseAbs().maxCoeff());
        for (double v : row)
            whole = whole && v == std::nearbyint(v);
    }

    const bool offsetBinary = restLevel > 16384;
    if (options.units) {
        out.units = *options.units;
    } else {
        out.units = offsetBinary || (whole && fastest > 0) || fastest > 2000 ? GyroUnits::Counts
                    : fastest > 20 ? GyroUnits::DegreesPerSecond
                                   : GyroUnits::RadiansPerSecond;
        out.warnings.push_back(fmt::format(
            "the gyroscope's values ({}fastest {:.4g}) were taken as {}; pass --gyro-units to "
            "say",
            whole ? "whole numbers, " : "", fastest, gyroUnitsName(out.units)));
    }
    switch (out.units) {
    case GyroUnits::RadiansPerSecond:
        out.scale = 1;
        break;
    case GyroUnits::DegreesPerSecond:
        out.scale = kRadiansPerDegree;
        break;
    case GyroUnits::Counts:
        out.countOffset = options.countOffset.value_or(offsetBinary ? 32768 : 0);
        if (options.scale) {
            out.scale = *options.scale;
        } else if (offsetBinary) {
            return fail(ErrorKind::InvalidArgs,
                        "the gyroscope's values rest near 32768 (offset-binary counts of an "
                        "unknown range): pass --gyro-scale (rad/s per count)");
        } else {
            out.scale = kMpu6050GyroScale250;
            out.warnings.push_back(
                "the gyroscope's counts were taken at the MPU6050's +-250 deg/s range "
                "(131 counts per deg/s); pass --gyro-scale to say");
        }
        break;
    }
    if (!(out.scale > 0) || !std::isfinite(out.scale))
        return fail(ErrorKind::InvalidArgs, "the gyroscope's scale must be a positive number");
    return out;
}

constexpr EnumName<GyroUnits> kGyroUnitsNames[] = {{GyroUnits::RadiansPerSecond, "rad/s"},
                                                   {GyroUnits::DegreesPerSecond, "deg/s"},
                                                   {GyroUnits::Counts, "counts"}};

const char* gyroUnitsName(GyroUnits units) {
    return enumName(kGyroUnitsNames, units);
}

std::optional<GyroUnits> parseGyroUnits(std::string_view name) {
    return enumFromName(kGyroUnitsNames, name);
}

Result<GyroRecordingResult>
calibrateGyroFromRecording(const Recording& recording, const std::vector<SampleRange>& intervals,
                           const std::function<Vec3(const Vec3&)>& accel,
                           const GyroRecordingOptions& options) {
    if (recording.gyro.empty())
        return fail(ErrorKind::InvalidArgs,
                    "the recording has no gyroscope columns (gx, gy, gz, or a gyro file)");
    if (recording.gyro.size() != recording.counts.size())
        return fail(ErrorKind::InvalidArgs, "the gyroscope's rows do not pair with the "
                                            "accelerometer's");
    if (intervals.size() < 2)
        return fail(ErrorKind::Rejected, "fewer than two rests: nothing to measure the "
                                         "gyroscope between");
    for (const SampleRange& rest : intervals)
        if (rest.size() == 0 || rest.end > recording.gyro.size())
            return fail(ErrorKind::InvalidArgs, "a rest outside the recording");

    auto scaling = gyroScalingOf(recording, intervals, options);
    if (!scaling)
        return std::unexpected(scaling.error());
    Result<GyroRecordingResult> result = GyroRecordingResult{};
    GyroRecordingResult& out = *result;
    out.scaling = std::move(*scaling);
    const auto rate = [&](size_t i) { return out.scaling.toRadians(recording.gyro[i]); };

    // The bias: each rest's mean, averaged; its error from their spread (a
    // warming chip's bias moves between rests more than noise explains).
    std::vector<Vec3> restBias;
    for (const SampleRange& rest : intervals)
        restBias.push_back(out.scaling.toRadians(meanOf(recording.gyro, rest)));
    Vec3 sum = Vec3::Zero();
    for (const Vec3& b : restBias)
        sum += b;
    out.bias = sum / double(restBias.size());
    Vec3 spread = Vec3::Zero();
    for (const Vec3& b : restBias)
        spread += (b - out.bias).cwiseAbs2();
    out.biasStderr =
        (spread / double(restBias.size() - 1)).cwiseSqrt() / std::sqrt(double(restBias.size()));
    out.rests = intervals.size();

    // The moves: from the last reading of one rest to the first of the
    // next, at the recording's nominal rate.  Time columns are not used for
    // the steps: imu_tk's t265 file prints 200 Hz times to 0.01 s.
    std::vector<fit::GyroMove> moves;
    const double dt = 1 / recording.rateHz;
    for (size_t k = 0; k + 1 < intervals.size(); ++k) {
        fit::GyroMove move;
        for (size_t i = intervals[k].end - 1; i <= intervals[k + 1].begin; ++i) {
            move.rates.push_back(rate(i));
            move.dt.push_back(dt);
        }
        move.gravityBefore = accel(meanOf(recording.counts, intervals[k]));
        move.gravityAfter = accel(meanOf(recording.counts, intervals[k + 1]));
        moves.push_back(std::move(move));
    }

    auto fitted = fit::fitGyro(moves, out.bias, options.fit);
    if (!fitted)
        return fail(fitted.error(), "the gyroscope");
    out.fit = std::move(*fitted);
    if (moves.size() >= 2 * options.fit.minMoves) {
        auto heldOut = fit::gyroHeldOut(moves, out.bias, options.fit);
        if (heldOut)
            out.heldOut = *heldOut;
    }
    const fit::GyroVerdict verdict =
        fit::judgeGyroFit(out.fit, out.heldOut, 2 * options.fit.minMoves, "rests");
    out.scaleApplies = verdict.applies;
    out.verdict = verdict.text;
    return result;
}

nlohmann::json gyroFitToJson(const fit::GyroFit& fit,
                             const std::optional<fit::GyroHeldOut>& heldOut, bool scaleApplies,
                             const std::string& verdict) {
    const auto vec = [](const Vec3& v) { return nlohmann::json::array({v(0), v(1), v(2)}); };
    nlohmann::json misalignment = nlohmann::json::array();
    for (int row = 0; row < 3; ++row)
        misalignment.push_back(
            nlohmann::json::array({fit.model.misalignment(row, 0), fit.model.misalignment(row, 1),
                                   fit.model.misalignment(row, 2)}));
    nlohmann::json out{
        {"moves", fit.moves},
        {"rotation_deg", vec(fit.rotationDegrees)},
        {"scale", vec(fit.model.scale)},
        {"scale_stderr", vec(fit.scaleStderr)},
        {"misalignment", misalignment},
        {"misalignment_stderr", fit.misalignmentStderr},
        {"determined", fit.determined},
        {"undetermined", fit.undetermined},
        {"converged", fit.converged},
        {"rms_error_deg", fit.rmsErrorDegrees},
        {"rms_error_uncorrected_deg", fit.rmsErrorUncorrectedDegrees},
        {"scale_applies", scaleApplies},
        {"verdict", verdict},
    };
    if (heldOut)
        out["held_out"] = {{"moves", heldOut->moves},
                           {"folds", heldOut->folds},
                           {"rms_error_deg", heldOut->rmsErrorDegrees},
                           {"rms_error_uncorrected_deg", heldOut->rmsErrorUncorrectedDegrees}};
    return out;
}

nlohmann::json gyroResultToJson(const GyroRecordingResult& r) {
    const auto vec = [](const Vec3& v) { return nlohmann::json::array({v(0), v(1), v(2)}); };
    nlohmann::json out = gyroFitToJson(r.fit, r.heldOut, r.scaleApplies, r.verdict);
    out["units"] = "rad/s"; // of the bias, as the wizard's gyro report
    out["file_units"] = gyroUnitsName(r.scaling.units);
    out["scale_rad_s_per_unit"] = r.scaling.scale;
    out["count_offset"] = r.scaling.countOffset;
    out["bias"] = vec(r.bias);
    out["bias_stderr"] = vec(r.biasStderr);
    out["rests"] = r.rests;
    out["warnings"] = r.scaling.warnings;
    return out;
}

} // namespace accel
