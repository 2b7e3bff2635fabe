// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/calibrate.h"

#include <cmath>

#include <fmt/format.h>

#include "capture/pose_design.h"
#include "fit/design.h"
#include "fit/gravity.h"
#include "fit/plausibility.h"

namespace accel {

namespace {

constexpr double kMg = 9.80665e-3; // m/s^2 per mg

// Local g anywhere on the Earth's surface lies within these bounds.
constexpr double kMinGravity = 9.7;
constexpr double kMaxGravity = 9.9;

// Above this, the design is usable but weakly determines some terms.
constexpr double kWarnConditioning = 50.0;

// A leave-one-out error above this says a pose moved or the sensor is not
// linear: the fit is still returned, with a warning.
constexpr double kWarnLeaveOneOut = 5.0 * kMg;

std::unexpected<CalibrationFailure> failure(std::string reason,
                                            std::vector<PoseRejection> rejections = {}) {
    return std::unexpected(CalibrationFailure{std::move(reason), std::move(rejections)});
}

struct Gravity {
    double value;
    GravitySource source;
};

Gravity resolveGravity(const Capture& capture, const CalibrateOptions& options) {
    if (options.gravity)
        return {*options.gravity, GravitySource::Option};
    if (capture.gravity)
        return {*capture.gravity, GravitySource::Capture};
    if (options.latitudeDeg)
        return {normalGravity(*options.latitudeDeg, options.altitudeM.value_or(0)),
                GravitySource::Location};
    return {kStandardGravity, GravitySource::Default};
}

bool isFace(const Vec3& mean) {
    return mean.cwiseAbs().maxCoeff() / mean.norm() > std::cos(15.0 * M_PI / 180.0);
}

// RMS of |A| - g of the six-position model at the poses it did not use.
double sixPositionHeldOutRms(const SixPositionResult& six, std::span<const Vec3> means,
                             double gravity) {
    double sum = 0;
    size_t n = 0;
    for (int pass = 0; pass < 2 && n == 0; ++pass) {
        for (const Vec3& m : means) {
            if (pass == 0 && isFace(m))
                continue;
            const double r = six.model.correct(m).norm() - gravity;
            sum += r * r;
            ++n;
        }
    }
    return std::sqrt(sum / static_cast<double>(n));
}

} // namespace

const char* gravitySourceName(GravitySource source) {
    switch (source) {
    case GravitySource::Option:
        return "option";
    case GravitySource::Capture:
        return "capture";
    case GravitySource::Location:
        return "location";
    case GravitySource::Default:
        break;
    }
    return "default";
}

std::expected<CalibrationReport, CalibrationFailure> calibrate(const Capture& input,
                                                               const CalibrateOptions& options) {
    // Copy the samples only when the scale is overridden: a capture can be
    // megabytes of counts.
    std::optional<Capture> rescaled;
    if (options.scale) {
        rescaled = input;
        rescaled->scale = *options.scale;
    }
    const Capture& capture = rescaled ? *rescaled : input;
    if (!(capture.scale > 0) || !std::isfinite(capture.scale))
        return failure("the capture has no valid scale (m/s^2 per count)");
    if (capture.poses.empty())
        return failure("the capture has no poses");

    const Gravity g = resolveGravity(capture, options);
    if (!(g.value >= kMinGravity && g.value <= kMaxGravity))
        return failure(fmt::format("g = {} m/s^2 is not a local gravity on Earth ({}-{} m/s^2)",
                                   g.value, kMinGravity, kMaxGravity));

    CalibrationReport report;
    report.scale = capture.scale;
    report.gravity = g.value;
    report.gravitySource = g.source;
    if (g.source == GravitySource::Default)
        report.warnings.push_back(
            "no local g given: used 9.80665 m/s^2 (standard gravity); local g differs by up to "
            "0.3 %, which scales every reading; pass g or latitude and altitude");

    ScreeningResult screening = screenCapture(capture, options.screening);
    for (auto& warning : screening.warnings)
        report.warnings.push_back(std::move(warning));
    const bool drop = options.dropRejectedPoses.value_or(capture.fromRecording);
    if (!screening.rejections.empty()) {
        if (!drop) {
            // The reason first: the rejections are moved into the failure.
            std::string reason = fmt::format("{} of {} poses rejected", screening.rejections.size(),
                                             capture.poses.size());
            return failure(std::move(reason), std::move(screening.rejections));
        }
        for (const PoseRejection& r : screening.rejections)
            report.warnings.push_back(
                fmt::format("pose {} ({}) not used: {}", r.pose, r.label, r.reason));
        report.rejections = std::move(screening.rejections);
    }

    std::vector<Vec3> means;
    for (const ScreenedPose& pose : screening.accepted)
        means.push_back(pose.mean);
    if (const auto reason = checkDesignSpans(means))
        return failure(*reason, std::move(report.rejections));
    report.designConditioning = designConditioning(means);
    if (report.designConditioning > kWarnConditioning)
        report.warnings.push_back(fmt::format(
            "the design is poorly conditioned ({:.0f}): some cross-axis terms are weakly "
            "determined; tilt in all three planes (x-y, y-z, z-x)",
            report.designConditioning));

    FitOptions fitOptions;
    fitOptions.gravity = g.value;
    fitOptions.maxIterations = options.maxIterations;
    fitOptions.maxConditioning = 1000;
    auto fit = fitCalibration(means, fitOptions);
    if (!fit)
        return failure(fit.error().message, std::move(report.rejections));
    report.fit = std::move(*fit);

    if (!isSymmetricPositiveDefinite(report.fit.model.S))
        return failure("the fitted S is not symmetric positive definite",
                       std::move(report.rejections));
    const Plausibility plausibility = checkPlausible(report.fit.model);
    if (!plausibility.ok()) {
        std::string reason = "implausible calibration: ";
        for (size_t i = 0; i < plausibility.rejections.size(); ++i)
            reason += (i ? "; " : "") + plausibility.rejections[i];
        return failure(reason, std::move(report.rejections));
    }
    for (const std::string& w : plausibility.warnings)
        report.warnings.push_back(w);

    if (means.size() == 9)
        report.warnings.push_back(
            "nine poses: the fit passes through them exactly, so they cannot show its accuracy; "
            "capture 12 or 18 poses for a leave-one-out estimate");
    if (report.fit.leaveOneOutRms && *report.fit.leaveOneOutRms > kWarnLeaveOneOut)
        report.warnings.push_back(fmt::format(
            "leave-one-out error {:.2f} mg: a pose may have moved, or the sensor is not linear",
            *report.fit.leaveOneOutRms / kMg));
    if (!report.fit.converged)
        report.warnings.push_back("the fit stopped at its iteration limit before converging");

    report.sixPosition = fitSixPosition(means, g.value);
    if (report.sixPosition)
        report.sixPositionRms = sixPositionHeldOutRms(*report.sixPosition, means, g.value);

    for (size_t i = 0; i < screening.accepted.size(); ++i) {
        const ScreenedPose& pose = screening.accepted[i];
        PoseSummary summary;
        summary.pose = pose.pose;
        summary.label = pose.label;
        summary.meanCounts = pose.meanCounts;
        summary.stdCounts = pose.stdCounts;
        summary.count = pose.count;
        summary.dropped = pose.dropped;
        summary.total = pose.total;
        summary.residual = i < report.fit.residuals.size() ? report.fit.residuals[i] : 0.0;
        report.poses.push_back(std::move(summary));
    }
    return report;
}

} // namespace accel
