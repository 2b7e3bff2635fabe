// SPDX-License-Identifier: LGPL-2.1-or-later
#include "drift/offset_refinement.h"

#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "fit/gravity.h"

namespace accel {

namespace {

// One typical rest per orientation, uncorrected V (m/s^2): fixed storage.
struct RestMeans {
    std::array<Vec3, DriftEstimator::kClusters> v;
    size_t count = 0;
};

double restResidual(const CalibrationModel& model, const Vec3& offset, const Vec3& v, double g) {
    return (model.S * (v - offset)).norm() - g;
}

// Smallest eigenvalue of the mean u u^T of the residuals' gradient
// directions (all but `skip`): how well the orientations pin down O.
double orientationSpread(const CalibrationModel& model, const Vec3& offset, const RestMeans& rests,
                         size_t skip) {
    Mat3 sum = Mat3::Zero();
    double n = 0;
    for (size_t i = 0; i < rests.count; ++i) {
        if (i == skip)
            continue;
        const Vec3 u = (model.S.transpose() * model.S * (rests.v[i] - offset)).normalized();
        sum += u * u.transpose();
        ++n;
    }
    if (n == 0)
        return 0;
    return Eigen::SelfAdjointEigenSolver<Mat3>(sum / n).eigenvalues()(0);
}

// Gauss-Newton on O with S fixed, over every rest but `skip`.
Vec3 fitOffsetWithSFixed(const CalibrationModel& model, const RestMeans& rests, size_t skip,
                         double g, int maxIterations) {
    Vec3 offset = model.O;
    for (int iteration = 0; iteration < maxIterations; ++iteration) {
        Mat3 h = Mat3::Zero();
        Vec3 b = Vec3::Zero();
        for (size_t i = 0; i < rests.count; ++i) {
            if (i == skip)
                continue;
            const Vec3 a = model.S * (rests.v[i] - offset);
            const double norm = a.norm();
            // d(|a| - g)/dO = -(S^T a)^T / |a|
            const Vec3 j = -(model.S.transpose() * a) / norm;
            h += j * j.transpose();
            b += j * (norm - g);
        }
        const Vec3 step = -h.ldlt().solve(b);
        if (!step.allFinite())
            break;
        offset += step;
        if (step.norm() < 1e-10)
            break;
    }
    return offset;
}

} // namespace

std::expected<OffsetRefinement, std::string> refineOffset(const CalibrationModel& model,
                                                          std::span<const DriftCluster> clusters,
                                                          const RefinementOptions& options) {
    RestMeans rests;
    OffsetRefinement result;
    for (const DriftCluster& cluster : clusters) {
        // Two rests at least: one alone may be the odd one.
        if (!cluster.used || cluster.kept < 2 || rests.count == rests.v.size())
            continue;
        const DriftRest typical = cluster.typical();
        rests.v[rests.count++] = Vec3(typical.raw[0], typical.raw[1], typical.raw[2]);
        result.stillPeriods += cluster.kept;
    }
    result.orientations = static_cast<unsigned>(rests.count);
    if (rests.count < options.minOrientations)
        return std::unexpected(fmt::format("rests in {} orientations (twice each), {} needed",
                                           rests.count, options.minOrientations));
    const double wholeSpread = orientationSpread(model, model.O, rests, rests.count);
    if (!(wholeSpread >= options.minSpread))
        return std::unexpected(
            fmt::format("the orientations do not span the sphere (spread {:.3f}, {:.3f} needed)",
                        wholeSpread, options.minSpread));

    const double g = options.gravity;
    double before = 0, heldOut = 0, after = 0;
    result.offset = fitOffsetWithSFixed(model, rests, rests.count, g, options.maxIterations);
    for (size_t i = 0; i < rests.count; ++i) {
        const double now = restResidual(model, model.O, rests.v[i], g);
        // An orientation whose absence leaves the others flat predicts
        // nothing: it keeps its current error (no credit for the refit).
        double predicted = now;
        if (orientationSpread(model, model.O, rests, i) >= options.minSpread / 2)
            predicted =
                restResidual(model, fitOffsetWithSFixed(model, rests, i, g, options.maxIterations),
                             rests.v[i], g);
        const double fitted = restResidual(model, result.offset, rests.v[i], g);
        before += now * now;
        heldOut += predicted * predicted;
        after += fitted * fitted;
    }
    const double n = static_cast<double>(rests.count);
    result.beforeMg = std::sqrt(before / n) / kMilliG;
    result.heldOutMg = std::sqrt(heldOut / n) / kMilliG;
    result.afterMg = std::sqrt(after / n) / kMilliG;
    if (!result.offset.allFinite())
        return std::unexpected(std::string("the refit did not converge"));
    const double gain = result.beforeMg - result.heldOutMg;
    if (!(gain >= options.minGainMg && gain >= options.minGainFraction * result.beforeMg))
        return std::unexpected(fmt::format(
            "no clear gain: |a| - g would go from {:.2f} to {:.2f} mg RMS at orientations "
            "each refit did not see",
            result.beforeMg, result.heldOutMg));
    return result;
}

} // namespace accel
