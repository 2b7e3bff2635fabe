// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/calibrate.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "base/enum_names.h"
#include "base/number_format.h"
#include "capture/pose_design.h"
#include "capture/pose_samples.h"
#include "fit/design.h"
#include "fit/gravity.h"
#include "fit/plausibility.h"

namespace accel {

namespace {

constexpr double kMg = kMilliG;

// Above this, the design is usable but weakly determines some terms.
constexpr double kWarnConditioning = 50.0;

// A leave-one-out error above this says a pose moved or the sensor is not
// linear: the fit is still returned, with a warning.
constexpr double kWarnLeaveOneOut = 5.0 * kMg;

std::unexpected<CalibrationFailure> failure(std::string reason,
                                            std::vector<PoseRejection> rejections = {}) {
    return std::unexpected(CalibrationFailure{std::move(reason), std::move(rejections)});
}

struct LocalGravity {
    double value;
    GravitySource source;
};

// The one rule (fit/gravity.h) for whichever source gives g.
Result<LocalGravity> resolveGravity(const Capture& capture, const CalibrateOptions& options) {
    if (options.gravity.value) {
        auto g = Gravity::fromValue(*options.gravity.value);
        if (!g)
            return fail(g.error(), "g");
        return LocalGravity{g->value(), GravitySource::Option};
    }
    if (capture.gravity) {
        auto g = Gravity::fromValue(*capture.gravity);
        if (!g)
            return fail(g.error(), "the capture's g");
        return LocalGravity{g->value(), GravitySource::Capture};
    }
    auto g = options.gravity.resolve();
    if (!g)
        return fail(g.error(), "local gravity");
    if (*g)
        return LocalGravity{(*g)->value(), GravitySource::Location};
    return LocalGravity{kStandardGravity, GravitySource::Default};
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

// Means of each pose in the file's own numbers, with non-numbers and gross
// outliers left out (pose_samples.h): a few corrupted lines must not decide
// the unit or the scale.
std::vector<Vec3> rawPoseMeans(const Capture& capture) {
    std::vector<Vec3> means;
    for (const RawPose& pose : capture.poses)
        if (const auto mean = robustPoseMean(pose.counts))
            means.push_back(*mean);
    return means;
}

CaptureUnits unitsFromMagnitude(double magnitude) {
    if (magnitude >= 0.5 && magnitude <= 2.0)
        return CaptureUnits::G;
    if (magnitude >= 5.0 && magnitude <= 20.0)
        return CaptureUnits::MetresPerSecond2;
    return CaptureUnits::Counts;
}

// Pooled RMS spread of the residuals about their orientation group's mean.
std::optional<double> repeatSpread(std::span<const double> residuals,
                                   std::span<const size_t> groups) {
    std::map<size_t, std::vector<double>> byGroup;
    for (size_t i = 0; i < residuals.size(); ++i)
        byGroup[groups[i]].push_back(residuals[i]);
    double squares = 0;
    size_t freedom = 0;
    for (const auto& [group, values] : byGroup) {
        if (values.size() < 2)
            continue;
        double mean = 0;
        for (double v : values)
            mean += v;
        mean /= static_cast<double>(values.size());
        for (double v : values)
            squares += (v - mean) * (v - mean);
        freedom += values.size() - 1;
    }
    if (freedom == 0)
        return std::nullopt;
    return std::sqrt(squares / static_cast<double>(freedom));
}

// The poses' temperatures (issue 16): what the calibration was made at.
void setPoseTemperatures(CalibrationReport& report, const Capture& capture) {
    double sum = 0, lo = 0, hi = 0;
    size_t n = 0;
    for (const RawPose& pose : capture.poses) {
        if (!pose.temperatureC)
            continue;
        const double t = *pose.temperatureC;
        lo = n ? std::min(lo, t) : t;
        hi = n ? std::max(hi, t) : t;
        sum += t;
        ++n;
    }
    if (n == 0)
        return;
    report.temperatureC = sum / double(n);
    report.temperatureSpreadC = hi - lo;
}

} // namespace

bool looksOffsetBinary(std::span<const Vec3> means) {
    return std::all_of(means.begin(), means.end(), [](const Vec3& m) {
        return (m.array() > 32768 - 20480).all() && (m.array() < 32768 + 20480).all();
    });
}

std::expected<CaptureValues, std::string> resolveUnits(const Capture& capture,
                                                       const CalibrateOptions& options,
                                                       double gravity,
                                                       std::vector<std::string>& notes) {
    const std::vector<Vec3> means = rawPoseMeans(capture);
    CaptureValues values;
    // g++ 12 sees a maybe-uninitialized optional in the ?: form.
    bool isStated = true;
    CaptureUnits statedUnits = capture.units;
    if (options.units)
        statedUnits = *options.units;
    else if (!capture.unitsStated)
        isStated = false;
    double offset = options.countOffset.value_or(capture.countOffset);
    if (means.empty()) {
        values.units = isStated ? statedUnits : CaptureUnits::Counts;
        values.scale = options.scale.value_or(capture.scale);
        values.countOffset = offset;
        return values; // nothing to judge: screening says why per pose
    }
    std::vector<double> magnitudes;
    for (const Vec3& m : means)
        magnitudes.push_back(m.norm());
    const double raw = medianInPlace(magnitudes);
    const bool offsetBinary = looksOffsetBinary(means);
    const CaptureUnits detected = unitsFromMagnitude(raw);

    values.units = isStated ? statedUnits : detected;
    if (!isStated) {
        if (detected == CaptureUnits::Counts && offsetBinary && !options.countOffset) {
            offset = 32768;
            notes.push_back("every axis reads about 32768: the counts were taken as "
                            "offset-binary (--count-offset 32768)");
        }
        notes.push_back(fmt::format("the file does not state its unit: |v| is {:.4g} on "
                                    "average, so the values were taken as {}; pass --units to "
                                    "state it",
                                    raw, captureUnitsName(detected)));
    }
    values.countOffset = values.units == CaptureUnits::Counts ? offset : 0;
    values.scale = values.units == CaptureUnits::Counts ? options.scale.value_or(capture.scale)
                   : values.units == CaptureUnits::G    ? kStandardGravity
                                                        : 1.0;
    if (!(values.scale > 0) || !std::isfinite(values.scale))
        return std::unexpected("the capture has no valid scale (m/s^2 per count): pass --scale");

    magnitudes.clear();
    for (const Vec3& m : means)
        magnitudes.push_back(((m - Vec3::Constant(values.countOffset)) * values.scale).norm());
    const double magnitude = medianInPlace(magnitudes);
    if (std::abs(magnitude / gravity - 1) <= 0.25)
        return values;

    // One sentence for the whole file: the cause and the option that fixes it.
    if (values.units == CaptureUnits::Counts) {
        if (offsetBinary && values.countOffset == 0)
            return std::unexpected(fmt::format(
                "every axis reads about 32768 counts: the data are offset-binary (unsigned) "
                "counts; pass --count-offset 32768, and --scale with the sensor's m/s^2 per "
                "count"));
        if (detected != CaptureUnits::Counts)
            return std::unexpected(fmt::format(
                "the readings are {:.4g} m/s^2 taken as counts at {:.6g} m/s^2 per count, not "
                "gravity ({:.4f}): the values (|v| = {:.4g}) look like {}; pass --units {}",
                magnitude, values.scale, gravity, raw, captureUnitsName(detected),
                captureUnitsName(detected)));
        const double counts = magnitude / values.scale;
        return std::unexpected(fmt::format(
            "the readings are {:.4g} m/s^2 ({:.0f} counts at {:.6g} m/s^2 per count), not gravity "
            "({:.4f}): the scale is wrong; pass --scale with the sensor's m/s^2 per count "
            "(about {:.4g} would make them read g)",
            magnitude, counts, values.scale, gravity, gravity / counts));
    }
    if (detected == CaptureUnits::Counts)
        return std::unexpected(fmt::format(
            "the readings are {:.4g} m/s^2 taken as {}, not gravity ({:.4f}): the values (|v| = "
            "{:.4g}) look like raw counts; pass --units counts and --scale",
            magnitude, captureUnitsName(values.units), gravity, raw));
    return std::unexpected(fmt::format(
        "the readings are {:.4g} m/s^2 taken as {}, not gravity ({:.4f}): the values (|v| = "
        "{:.4g}) look like {}; pass --units {}",
        magnitude, captureUnitsName(values.units), gravity, raw, captureUnitsName(detected),
        captureUnitsName(detected)));
}

const char* gravitySourceName(GravitySource source) {
    static constexpr EnumName<GravitySource> kGravitySourceNames[] = {
        {GravitySource::Default, "default"},
        {GravitySource::Option, "option"},
        {GravitySource::Capture, "capture"},
        {GravitySource::Location, "location"}};
    return enumName(kGravitySourceNames, source);
}

std::expected<CalibrationReport, CalibrationFailure> calibrate(const Capture& input,
                                                               const CalibrateOptions& options) {
    const Capture& capture = input;
    if (!options.scale && capture.units == CaptureUnits::Counts && capture.unitsStated &&
        !(capture.scale > 0 && std::isfinite(capture.scale)))
        return failure("the capture has no valid scale (m/s^2 per count)");
    if (capture.poses.empty())
        return failure("the capture has no poses");

    const auto resolved = resolveGravity(capture, options);
    if (!resolved)
        return failure(resolved.error().message);
    const LocalGravity g = *resolved;

    std::vector<std::string> notes = capture.warnings;
    const auto values = resolveUnits(capture, options, g.value, notes);
    if (!values)
        return failure(values.error());

    CalibrationReport report;
    report.warnings = std::move(notes);
    report.scale = values->scale;
    report.units = values->units;
    report.countOffset = values->countOffset;
    report.gravity = g.value;
    report.gravitySource = g.source;
    if (g.source == GravitySource::Default)
        report.warnings.push_back(
            fmt::format("no local g given: used {} m/s^2 (standard gravity); local g differs by "
                        "up to 0.3 %, which scales every reading; pass g or latitude and altitude",
                        formatDouble(kStandardGravity)));

    setPoseTemperatures(report, capture);

    if (capture.meansOnly)
        report.warnings.push_back("pose means only: stillness, motion and invalid samples could "
                                  "not be screened; each mean is trusted as a still pose");
    ScreeningResult screening = screenCapture(capture, options.screening, *values);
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
    std::vector<size_t> groups;
    for (const ScreenedPose& pose : screening.accepted) {
        means.push_back(pose.mean);
        groups.push_back(pose.group);
    }
    std::string designWarning;
    if (const auto reason = checkDesignSpans(means, &designWarning))
        return failure(*reason, std::move(report.rejections));
    if (!designWarning.empty())
        report.warnings.push_back(designWarning);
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
    fitOptions.groups = groups;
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

    report.distinct = screening.distinct;
    report.repeats = means.size() - screening.distinct;
    report.repeatSpread = repeatSpread(report.fit.residuals, groups);

    if (screening.distinct == 9)
        report.warnings.push_back(
            means.size() == 9
                ? "nine poses: the fit passes through them exactly, so they cannot show its "
                  "accuracy; capture 12 or 18 poses for a leave-one-out estimate"
                : "nine distinct orientations: the fit passes through them (repeats only average "
                  "them), so they cannot show its accuracy; capture 12 or 18 orientations for a "
                  "leave-one-out estimate");
    if (report.fit.leaveOneOutRms && *report.fit.leaveOneOutRms > kWarnLeaveOneOut)
        report.warnings.push_back(fmt::format(
            "leave-one-out error {:.2f} mg: a pose may have moved, or the sensor is not linear",
            *report.fit.leaveOneOutRms / kMg));
    if (!report.fit.converged)
        report.warnings.push_back("the fit stopped at its iteration limit before converging");

    // The warm-up rule (calibrate.h): a fit whose poses the die's drift may
    // have biased by more than its own accuracy figure is refused.
    if (report.temperatureSpreadC) {
        const double bias = kWorstOffsetDriftMgPerC * *report.temperatureSpreadC * kMg;
        const double accuracy = report.fit.leaveOneOutRms.value_or(kThermalBiasLimitMg * kMg);
        report.thermalBias = bias;
        if (bias > accuracy)
            return failure(fmt::format(
                "the die temperature changed by {:.2f} degC across the poses: up to {:.2f} mg of "
                "offset drift (the datasheet's worst {} mg/degC), more than the {:.2f} mg "
                "accuracy {}; let the board warm up until its temperature settles, then run "
                "again",
                *report.temperatureSpreadC, bias / kMg, kWorstOffsetDriftMgPerC, accuracy / kMg,
                report.fit.leaveOneOutRms ? "the fit's leave-one-out error states"
                                          : "a nine-orientation fit is held to"));
    }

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
        summary.droppedWhy = pose.droppedWhy;
        summary.total = pose.total;
        summary.residual = i < report.fit.residuals.size() ? report.fit.residuals[i] : 0.0;
        summary.repeatOf = pose.repeatOf;
        report.poses.push_back(std::move(summary));
    }
    return report;
}

} // namespace accel
