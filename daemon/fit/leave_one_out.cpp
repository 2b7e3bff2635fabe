// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/leave_one_out.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "fit/residual.h"

namespace accel::fit {

namespace {

/*
 * Mean leverage j(d) (J^T J)^-1 j(d)^T over specific-force directions d
 * uniform on the sphere, j(d) the residual's gradient at the reading the
 * solution maps to d: the trace of (J^T J)^-1 M, M the mean of j(d)^T j(d).
 * j(d) is a low-degree polynomial in d, which a spherical Fibonacci lattice
 * integrates closely with few points (256 and 1024 give the same figures in
 * tests/fit/accuracy_test.cpp); and being deterministic, a report never
 * changes between runs.
 */
double meanLeverageOnTheSphere(const CalibrationModel& solution,
                               const Eigen::LDLT<Hessian>& inverse) {
    constexpr int kPoints = 256;
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    const Mat3 reading = solution.S.inverse();
    Hessian moments = Hessian::Zero();
    for (int i = 0; i < kPoints; ++i) {
        const double z = 1 - (2 * i + 1) / static_cast<double>(kPoints);
        const double radius = std::sqrt(1 - z * z);
        const Vec3 d(radius * std::cos(golden * i), radius * std::sin(golden * i), z);
        Row j;
        residualAndGradient(solution, reading * d + solution.O, j);
        moments.selfadjointView<Eigen::Lower>().rankUpdate(j.transpose());
    }
    moments.triangularView<Eigen::StrictlyUpper>() = moments.transpose();
    return inverse.solve(moments).trace() / kPoints;
}

} // namespace

std::optional<LeaveOneOut> leaveOneOut(std::span<const Vec3> u, const CalibrationModel& solution,
                                       const RefineOptions& options,
                                       std::span<const size_t> groups) {
    if (u.size() <= 9)
        return std::nullopt;
    const bool grouped = groups.size() == u.size();
    auto groupOf = [&](size_t k) { return grouped ? groups[k] : k; };
    if (grouped) {
        // Nine orientations or fewer: leaving one out leaves a fit that cannot
        // determine the parameters, whatever its repeats.
        std::vector<size_t> distinct(groups.begin(), groups.end());
        std::sort(distinct.begin(), distinct.end());
        if (std::unique(distinct.begin(), distinct.end()) - distinct.begin() <= 9)
            return std::nullopt;
    }

    // fitCalibration() has checked the conditioning: J^T J is well inside
    // positive definite here.
    const Eigen::LDLT<Hessian> inverse(normalEquations(solution, u).jtj);
    if (inverse.info() != Eigen::Success)
        return std::nullopt;
    std::vector<double> leverage(u.size());
    for (size_t k = 0; k < u.size(); ++k) {
        Row j;
        residualAndGradient(solution, u[k], j);
        leverage[k] = j.dot(inverse.solve(j.transpose()));
    }

    LeaveOneOut estimate;
    std::vector<Vec3> rest;
    rest.reserve(u.size() - 1);
    std::vector<bool> done(u.size(), false);
    double squares = 0;
    double weighted = 0;
    for (size_t k = 0; k < u.size(); ++k) {
        if (done[k])
            continue;
        const size_t group = groupOf(k);
        rest.clear();
        std::vector<size_t> members;
        double groupLeverage = 0;
        for (size_t j = 0; j < u.size(); ++j) {
            if (groupOf(j) == group) {
                members.push_back(j);
                groupLeverage += leverage[j];
            } else {
                rest.push_back(u[j]);
            }
        }
        if (rest.size() < 9)
            return std::nullopt;
        const RefineResult refit = refine(rest, solution, options);
        for (size_t m : members) {
            done[m] = true;
            const double prediction = std::abs(residual(refit.model, u[m]));
            if (!std::isfinite(prediction))
                return std::nullopt;
            estimate.max = std::max(estimate.max, prediction);
            squares += prediction * prediction;
            weighted += std::clamp(1 - groupLeverage, 0.0, 1.0) * prediction * prediction;
        }
    }
    const double n = static_cast<double>(u.size());
    estimate.rms = std::sqrt(squares / n);
    estimate.expectedRms =
        std::sqrt((1 + meanLeverageOnTheSphere(solution, inverse)) * weighted / n);
    if (!std::isfinite(estimate.expectedRms))
        return std::nullopt;
    return estimate;
}

} // namespace accel::fit
