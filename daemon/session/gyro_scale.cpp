// SPDX-License-Identifier: LGPL-2.1-or-later
#include "session/gyro_scale.h"

#include <numbers>

#include <fmt/format.h>

#include "capture/gyro_recording.h"
#include "session/gyro_bias.h"

namespace accel {

namespace {

// Below this much turning about every axis the moves hold nothing to fit T
// and K from: a hand turns the board by 90 degrees or more from pose to pose,
// while a resting gyro's noise and the bias's error integrate to hundredths.
constexpr double kGyroMinTurnDegrees = 30;

// How far the moves turned the board about each axis, bias removed, degrees.
Vec3 turnedDegrees(std::span<const fit::GyroMove> moves, const Vec3& bias) {
    Vec3 total = Vec3::Zero();
    for (const fit::GyroMove& move : moves)
        for (size_t j = 0; j < move.rates.size(); ++j)
            total += (move.rates[j] - bias).cwiseAbs() * move.dt[j];
    return total * (180 / std::numbers::pi);
}

} // namespace

std::optional<GyroAxes> GyroScaleOutcome::axes() const {
    if (!verdict.applies || !fit)
        return std::nullopt;
    return GyroAxes{fit->model.scale, fit->model.misalignment};
}

GyroScaleOutcome fitGyroScaleOfRun(const CalibrationWizard& wizard, const CalibrationReport& report,
                                   double gyroScale, const Vec3& bias,
                                   const fit::GyroFitOptions& options) {
    GyroScaleOutcome out;
    const GyroMoveRecorder& recorded = wizard.gyroMoves();
    for (const DroppedGyroMove& dropped : recorded.dropped())
        out.warnings.push_back(dropped.reason);
    out.dropped = recorded.dropped().size();

    // Gravity at a pose: the calibrated accelerometer's reading of its mean.
    const CalibrationModel& model = report.fit.model;
    const auto gravityAt = [&](const Vec3& meanCounts) -> Vec3 {
        return model.S * (meanCounts * report.scale - model.O);
    };
    std::vector<fit::GyroMove> moves;
    for (const RecordedGyroMove& r : recorded.moves()) {
        fit::GyroMove move;
        move.rates.reserve(r.rates.size());
        for (const Vec3& counts : r.rates)
            move.rates.push_back(counts * gyroScale);
        move.dt = r.dt;
        move.gravityBefore = gravityAt(r.accelBefore);
        move.gravityAfter = gravityAt(r.accelAfter);
        moves.push_back(std::move(move));
    }
    out.moves = moves.size();

    // A board set down in each pose rather than turned to it (a jig, an
    // emulator): without rotation a fit only wanders along a flat cost, for
    // its whole iteration budget, while the bus waits.  Said, not tried.
    if (const Vec3 turned = turnedDegrees(moves, bias);
        !moves.empty() && turned.maxCoeff() < kGyroMinTurnDegrees) {
        out.verdict.text = fmt::format(
            "not applied: the moves do not determine the gyro's scale or misalignment: the "
            "board was not turned between the poses ({:.1f}, {:.1f}, {:.1f} degrees about x, "
            "y, z); turn it from pose to pose instead of setting it down",
            turned.x(), turned.y(), turned.z());
        return out;
    }

    auto fitted = fit::fitGyro(moves, bias, options);
    if (!fitted) {
        out.verdict.text = "not applied: " + fitted.error().message;
        return out;
    }
    out.fit = std::move(*fitted);
    // Each fit of the others must still hold options.minMoves; a fit the
    // moves do not determine is not applied whatever it holds out.
    if (out.fit->determined && moves.size() > options.minMoves)
        if (auto heldOut = fit::gyroLeaveOneMoveOut(moves, bias, options))
            out.heldOut = *heldOut;
    out.verdict = fit::judgeGyroFit(*out.fit, out.heldOut, options.minMoves + 1, "poses");
    // Within what a chip can be, or not stored (a fit so far out is broken).
    if (const std::optional<GyroAxes> axes = out.axes())
        if (Result<void> plausible = validateGyroAxes(*axes); !plausible)
            out.verdict = {false, "not applied: " + plausible.error().message};
    return out;
}

nlohmann::json gyroRunToJson(const GyroCalibration& gyro, const GyroScaleOutcome& scale) {
    nlohmann::json out = scale.fit ? gyroFitToJson(*scale.fit, scale.heldOut, scale.verdict.applies,
                                                   scale.verdict.text)
                                   : nlohmann::json{{"moves", scale.moves},
                                                    {"scale_applies", false},
                                                    {"verdict", scale.verdict.text}};
    out.update(gyroBiasToJson(gyro));
    out["rests"] = gyro.poses; // what the offline report calls the still periods
    out["moves_dropped"] = scale.dropped;
    out["warnings"] = scale.warnings;
    return out;
}

} // namespace accel
