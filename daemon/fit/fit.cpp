// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/fit.h"

#include <cerrno>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "fit/design.h"
#include "fit/ellipsoid_start.h"
#include "fit/leave_one_out.h"
#include "fit/levenberg_marquardt.h"
#include "fit/residual.h"

namespace accel {

namespace {

/*
 * |S|, the positive-definite square root of S^2.  |S w| = |(|S|) w| for every
 * w, so the residuals are unchanged; a sign-flipped eigenvalue (or -S) is the
 * same fit read through a reflection, which no real sensor has.
 */
std::optional<Mat3> positiveDefinite(const Mat3& S) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eigen(S);
    if (eigen.info() != Eigen::Success)
        return std::nullopt;
    const Vec3 magnitudes = eigen.eigenvalues().cwiseAbs();
    // A near-singular S would map a whole axis to nothing: not a sensor.
    if (!(magnitudes.minCoeff() > 1e-6 * magnitudes.maxCoeff()))
        return std::nullopt;
    const Mat3& v = eigen.eigenvectors();
    Mat3 result = v * magnitudes.asDiagonal() * v.transpose();
    // Exactly symmetric, so that isSymmetricPositiveDefinite() and a text
    // round trip see the same matrix.
    return Mat3((result + result.transpose()) / 2);
}

Result<void> checkInput(std::span<const Vec3> poseMeans, const FitOptions& options) {
    if (!(std::isfinite(options.gravity) && options.gravity > 0))
        return fail(-EINVAL, fmt::format("Failed to fit: gravity {} is not a positive number",
                                         options.gravity));
    if (options.maxIterations < 1 || !(options.tolerance > 0) || !(options.maxConditioning > 1))
        return fail(-EINVAL, "Failed to fit: invalid iteration cap, tolerance or conditioning");
    if (poseMeans.size() < 9)
        return fail(-EINVAL,
                    fmt::format("Failed to fit: nine parameters need at least nine poses, got {}",
                                poseMeans.size()));
    for (size_t k = 0; k < poseMeans.size(); ++k) {
        if (!poseMeans[k].allFinite())
            return fail(-EINVAL, fmt::format("Failed to fit: pose {} is not finite", k + 1));
    }
    return {};
}

Result<void> checkConditioning(double conditioning, const FitOptions& options,
                               std::string_view where) {
    if (conditioning <= options.maxConditioning)
        return {};
    return fail(-EINVAL, fmt::format("Failed to fit: the poses do not determine all nine "
                                     "parameters ({} conditioning {:.3g}, limit {:.3g}); "
                                     "add tilted poses in three different planes",
                                     where, conditioning, options.maxConditioning));
}

} // namespace

Result<FitResult> fitCalibration(std::span<const Vec3> poseMeans, const FitOptions& options) {
    if (auto valid = checkInput(poseMeans, options); !valid)
        return std::unexpected(valid.error());

    const double g = options.gravity;
    std::vector<Vec3> u;
    u.reserve(poseMeans.size());
    for (const Vec3& v : poseMeans)
        u.push_back(v / g);

    // Before iterating: a design that cannot determine the parameters would
    // let the iteration wander anywhere along the unobserved directions.
    if (auto spans = checkConditioning(designConditioning(u), options, "design"); !spans)
        return std::unexpected(spans.error());

    const fit::RefineOptions refineOptions{options.maxIterations, options.tolerance};
    const CalibrationModel start = fit::ellipsoidStart(u).value_or(CalibrationModel{});
    const fit::RefineResult refined = fit::refine(u, start, refineOptions);

    FitResult result;
    result.iterations = refined.iterations;
    result.converged = refined.converged;
    result.model.O = refined.model.O * g;
    const std::optional<Mat3> S = positiveDefinite(refined.model.S);
    if (!isFinite(refined.model) || !S)
        return fail(-EINVAL, "Failed to fit: the solution is singular or not finite");
    result.model.S = *S;

    // Conditioning at the solution, in normalised units (independent of g).
    CalibrationModel normalised{result.model.S, refined.model.O};
    result.conditioning = fit::conditionNumber(fit::normalEquations(normalised, u).jtj);
    if (auto spans = checkConditioning(result.conditioning, options, "solution"); !spans)
        return std::unexpected(spans.error());

    double sum = 0;
    result.residuals.reserve(u.size());
    for (const Vec3& v : u) {
        const double r = fit::residual(normalised, v) * g;
        result.residuals.push_back(r);
        sum += r * r;
    }
    result.residualRms = std::sqrt(sum / static_cast<double>(u.size()));

    if (options.leaveOneOut && u.size() <= kMaxLeaveOneOutPoses) {
        if (const auto loo = fit::leaveOneOut(u, normalised, refineOptions, options.groups)) {
            result.leaveOneOutRms = loo->rms * g;
            result.leaveOneOutMax = loo->max * g;
            result.leaveOneOutExpectedRms = loo->expectedRms * g;
        }
    }
    return result;
}

} // namespace accel
