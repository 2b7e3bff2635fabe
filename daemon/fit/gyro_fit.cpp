// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/gyro_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <fmt/format.h>

#include "fit/levenberg_marquardt.h"

namespace accel::fit {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;
constexpr int kParameters = 9;
// Where each misalignment term sits in T, in the parameter vector's order.
constexpr std::array<std::array<int, 2>, 6> kOffDiagonal{
    {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}}};
constexpr std::array<char, 3> kAxisNames{'x', 'y', 'z'};
// The stop rule of minimise(): no parameter moves by more than this (its
// size + 1) in an undamped step.  Far below any standard error (1e-4 at
// best), and above the rounding of the central differences (~1e-11).
constexpr double kGyroTolerance = 1e-9;
// Or no step lowers the cost by more than this fraction (the ftol that
// Eigen's MINPACK port had here): where the moves leave a direction
// undetermined the cost is flat along it and the steps only wander.
constexpr double kGyroCostTolerance = 1e-12;

// x = [T01 T02 T10 T12 T20 T21 kx ky kz]
using GyroParameters = ModelParameters; // nine doubles, as the accelerometer's
using MoveJacobian = Eigen::Matrix<double, 3, kParameters>;

GyroModel modelFrom(const GyroParameters& x, const Vec3& bias) {
    GyroModel model;
    for (size_t i = 0; i < kOffDiagonal.size(); ++i)
        model.misalignment(kOffDiagonal[i][0], kOffDiagonal[i][1]) = x(Eigen::Index(i));
    model.scale = x.tail<3>();
    model.bias = bias;
    return model;
}

GyroParameters identityParameters() {
    GyroParameters x = GyroParameters::Zero();
    x.tail<3>().setOnes();
    return x;
}

// The residual R^T g0 - g1 of one move, unit vectors.
Vec3 moveResidual(const GyroModel& model, const GyroMove& move) {
    const Mat3 rotation = integrateMove(model, move);
    return rotation.transpose() * move.gravityBefore.normalized() - move.gravityAfter.normalized();
}

/*
 * sum over the moves of |R^T g0 - g1|^2, and its normal equations from a
 * central-difference Jacobian, accumulated move by move (3 x 9 blocks): no
 * 3N x 9 matrix.  The step of parameter l is cbrt(eps) (|x_l| + 1), where
 * truncation (h^2) and rounding (eps / h) errors balance, ~1e-10 relative.
 */
class MovesProblem final : public NineParameterProblem {
public:
    MovesProblem(std::span<const GyroMove> moves, const Vec3& bias) : moves_(moves), bias_(bias) {}

    double cost(const GyroParameters& x) const override {
        const GyroModel model = modelFrom(x, bias_);
        double sum = 0;
        for (const GyroMove& move : moves_)
            sum += moveResidual(model, move).squaredNorm();
        return sum;
    }

    NormalEquations normalEquations(const GyroParameters& x) const override {
        const double relativeStep = std::cbrt(std::numeric_limits<double>::epsilon());
        std::array<GyroModel, kParameters> plus, minus;
        std::array<double, kParameters> width{};
        for (int l = 0; l < kParameters; ++l) {
            GyroParameters up = x, down = x;
            const double h = relativeStep * (std::abs(x(l)) + 1);
            up(l) += h;
            down(l) -= h;
            plus[size_t(l)] = modelFrom(up, bias_);
            minus[size_t(l)] = modelFrom(down, bias_);
            width[size_t(l)] = up(l) - down(l); // what the rounded steps span
        }
        const GyroModel model = modelFrom(x, bias_);
        NormalEquations equations;
        MoveJacobian jacobian;
        for (const GyroMove& move : moves_) {
            const Vec3 r = moveResidual(model, move);
            for (int l = 0; l < kParameters; ++l)
                jacobian.col(l) =
                    (moveResidual(plus[size_t(l)], move) - moveResidual(minus[size_t(l)], move)) /
                    width[size_t(l)];
            equations.jtj.noalias() += jacobian.transpose() * jacobian;
            equations.jtr.noalias() += jacobian.transpose() * r;
            equations.cost += r.squaredNorm();
        }
        return equations;
    }

private:
    std::span<const GyroMove> moves_;
    Vec3 bias_;
};

double rmsErrorDegrees(const GyroModel& model, std::span<const GyroMove> moves) {
    double sum = 0;
    for (const GyroMove& move : moves) {
        const double e = moveErrorDegrees(model, move);
        sum += e * e;
    }
    return moves.empty() ? 0 : std::sqrt(sum / double(moves.size()));
}

Result<void> checkMoves(std::span<const GyroMove> moves, size_t minMoves) {
    if (moves.size() < minMoves)
        return fail(ErrorKind::Rejected,
                    fmt::format("{} moves between rests; the gyroscope's nine parameters need at "
                                "least {}",
                                moves.size(), minMoves));
    for (size_t k = 0; k < moves.size(); ++k) {
        const GyroMove& move = moves[k];
        if (move.rates.size() != move.dt.size() || move.rates.empty())
            return fail(ErrorKind::InvalidArgs, fmt::format("move {}: no readings", k + 1));
        if (!move.gravityBefore.allFinite() || !move.gravityAfter.allFinite() ||
            move.gravityBefore.norm() == 0 || move.gravityAfter.norm() == 0)
            return fail(ErrorKind::InvalidArgs,
                        fmt::format("move {}: no gravity direction at a rest", k + 1));
        for (size_t j = 0; j < move.rates.size(); ++j)
            if (!move.rates[j].allFinite() || !std::isfinite(move.dt[j]) || move.dt[j] < 0)
                return fail(ErrorKind::InvalidArgs,
                            fmt::format("move {}: reading {} is not a finite rate", k + 1, j + 1));
    }
    return {};
}

} // namespace

Mat3 integrateMove(const GyroModel& model, const GyroMove& move) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Vec3 previous = model.correct(move.rates.front());
    for (size_t j = 0; j + 1 < move.rates.size(); ++j) {
        const Vec3 next = model.correct(move.rates[j + 1]);
        const Vec3 angle = 0.5 * (previous + next) * move.dt[j];
        const double theta = angle.norm();
        if (theta > 0)
            q = q * Eigen::Quaterniond(Eigen::AngleAxisd(theta, angle / theta));
        previous = next;
    }
    q.normalize();
    return q.toRotationMatrix();
}

double moveErrorDegrees(const GyroModel& model, const GyroMove& move) {
    const Vec3 predicted = integrateMove(model, move).transpose() * move.gravityBefore.normalized();
    const Vec3 found = move.gravityAfter.normalized();
    return std::atan2(predicted.cross(found).norm(), predicted.dot(found)) * kDegrees;
}

Vec3 rotationPerAxisDegrees(std::span<const GyroMove> moves) {
    Vec3 total = Vec3::Zero();
    for (const GyroMove& move : moves)
        for (size_t j = 0; j < move.rates.size(); ++j)
            total += move.rates[j].cwiseAbs() * move.dt[j];
    return total * kDegrees;
}

Result<GyroFit> fitGyro(std::span<const GyroMove> moves, const Vec3& bias,
                        const GyroFitOptions& options) {
    if (auto checked = checkMoves(moves, options.minMoves); !checked)
        return std::unexpected(checked.error());
    if (!bias.allFinite())
        return fail(ErrorKind::InvalidArgs, "the gyroscope's bias is not finite");

    const MovesProblem problem(moves, bias);
    const MinimiseResult solved =
        minimise(problem, identityParameters(),
                 RefineOptions{options.maxIterations, kGyroTolerance, kGyroCostTolerance});
    const GyroParameters& x = solved.x;

    GyroFit fit;
    fit.model = modelFrom(x, bias);
    fit.moves = moves.size();
    fit.iterations = solved.iterations;
    fit.converged = solved.converged;
    fit.rotationDegrees = rotationPerAxisDegrees(moves);
    fit.rmsErrorDegrees = rmsErrorDegrees(fit.model, moves);
    fit.rmsErrorUncorrectedDegrees = rmsErrorDegrees(modelFrom(identityParameters(), bias), moves);
    if (!x.allFinite())
        return fail(ErrorKind::Rejected, "the gyroscope fit diverged");

    // Standard errors from the Jacobian at the solution: s^2 (J^T J)^-1,
    // s^2 the residual variance (each move gives two independent equations:
    // its residual is nearly perpendicular to g1).
    const NormalEquations atSolution = problem.normalEquations(x);
    const double dof = std::max(1.0, 2.0 * double(moves.size()) - kParameters);
    const double variance = atSolution.cost / dof;
    const Eigen::JacobiSVD<Hessian> svd(atSolution.jtj, Eigen::ComputeFullV);
    const GyroParameters singular = svd.singularValues();
    const double floor = singular(0) * 1e-12;
    const GyroParameters inverse =
        singular.unaryExpr([&](double s) { return s > floor ? 1 / s : 0.0; });
    const Hessian covariance =
        variance * svd.matrixV() * inverse.asDiagonal() * svd.matrixV().transpose();
    GyroParameters stderrs;
    for (int l = 0; l < kParameters; ++l)
        stderrs(l) = std::sqrt(std::max(0.0, covariance(l, l)));
    // A direction the moves do not see at all has no finite error: the
    // parameters it moves (beyond rounding) are undetermined, whatever the
    // pseudo-inverse gives the others.
    std::array<bool, kParameters> unseen{};
    for (int s = 0; s < kParameters; ++s)
        if (singular(s) <= floor)
            for (int l = 0; l < kParameters; ++l)
                unseen[size_t(l)] = unseen[size_t(l)] || std::abs(svd.matrixV()(l, s)) > 0.1;
    for (size_t i = 0; i < 6; ++i)
        fit.misalignmentStderr[i] = stderrs(Eigen::Index(i));
    fit.scaleStderr = stderrs.tail<3>();

    // Beyond what a chip can be, a parameter was not found but wandered.
    std::array<bool, kParameters> implausible{};
    for (size_t i = 0; i < 6; ++i)
        implausible[i] = !(std::abs(x(Eigen::Index(i))) <= kMaxGyroMisalignment);
    for (int a = 0; a < 3; ++a)
        implausible[size_t(6 + a)] = !(std::abs(x(6 + a) - 1) <= kMaxGyroScaleError);
    const auto spread = [&](int l, double stderrValue, double unit, const char* what) {
        if (unseen[size_t(l)])
            return std::string("no rotation to fit it from");
        if (implausible[size_t(l)])
            return fmt::format("fitted {:.3g}, beyond what the chip can be", x(l));
        return fmt::format("+-{:.2g} {}", stderrValue * unit, what);
    };
    // The scales first, the least turned axis first: the likeliest cause,
    // which the verdict names (a wander along it loosens the others too).
    std::array<int, 3> byRotation{0, 1, 2};
    std::stable_sort(byRotation.begin(), byRotation.end(),
                     [&](int a, int b) { return fit.rotationDegrees(a) < fit.rotationDegrees(b); });
    for (int a : byRotation)
        if (unseen[size_t(6 + a)] || implausible[size_t(6 + a)] ||
            fit.scaleStderr(a) > options.maxScaleStderr) {
            fit.axisUndetermined[size_t(a)] = true;
            fit.undetermined.push_back(fmt::format(
                "the scale of {} ({}): the moves turn the board about {} by {:.0f} degrees in all",
                kAxisNames[size_t(a)], spread(6 + a, fit.scaleStderr(a), 100, "%"),
                kAxisNames[size_t(a)], fit.rotationDegrees(a)));
        }
    for (size_t i = 0; i < 6; ++i)
        if (unseen[i] || implausible[i] ||
            fit.misalignmentStderr[i] > options.maxMisalignmentStderr) {
            // T(r, c) multiplies the rate about c: turns about c determine it.
            fit.axisUndetermined[size_t(kOffDiagonal[i][1])] = true;
            fit.undetermined.push_back(
                fmt::format("misalignment T{}{} ({})", kAxisNames[size_t(kOffDiagonal[i][0])],
                            kAxisNames[size_t(kOffDiagonal[i][1])],
                            spread(int(i), fit.misalignmentStderr[i], kDegrees, "degrees")));
        }
    fit.determined = fit.converged && fit.undetermined.empty();
    return fit;
}

namespace {

Result<GyroHeldOut> gyroCrossValidation(std::span<const GyroMove> moves, const Vec3& bias,
                                        const GyroFitOptions& options, size_t folds) {
    GyroHeldOut out;
    out.folds = folds;
    double sum = 0, sumUncorrected = 0;
    const GyroModel uncorrected = modelFrom(identityParameters(), bias);
    for (size_t f = 0; f < folds; ++f) {
        std::vector<GyroMove> others;
        for (size_t k = 0; k < moves.size(); ++k)
            if (k % folds != f)
                others.push_back(moves[k]);
        auto fit = fitGyro(others, bias, options);
        if (!fit)
            return fail(fit.error(), "held-out check");
        for (size_t k = f; k < moves.size(); k += folds) {
            const double e = moveErrorDegrees(fit->model, moves[k]);
            const double u = moveErrorDegrees(uncorrected, moves[k]);
            sum += e * e;
            sumUncorrected += u * u;
            ++out.moves;
        }
    }
    if (out.moves > 0) {
        out.rmsErrorDegrees = std::sqrt(sum / double(out.moves));
        out.rmsErrorUncorrectedDegrees = std::sqrt(sumUncorrected / double(out.moves));
    }
    return out;
}

/*
 * The axes to advise turning about: of those the fit could not determine,
 * the ones turned less than half as much as the most turned axis (a wander
 * along an unturned axis's parameters loosens the others'); if none is,
 * all of them.
 */
std::array<bool, 3> axesToTurn(const GyroFit& fit) {
    std::array<bool, 3> lacking{};
    bool any = false;
    for (size_t a = 0; a < 3; ++a) {
        lacking[a] = fit.axisUndetermined[a] &&
                     fit.rotationDegrees(Eigen::Index(a)) < 0.5 * fit.rotationDegrees.maxCoeff();
        any = any || lacking[a];
    }
    return any ? lacking : fit.axisUndetermined;
}

// "x", "x and z", "x, y and z".
std::string axisList(const std::array<bool, 3>& axes) {
    std::vector<char> named;
    for (size_t a = 0; a < 3; ++a)
        if (axes[a])
            named.push_back(kAxisNames[a]);
    std::string out;
    for (size_t i = 0; i < named.size(); ++i)
        out += fmt::format("{}{}", i == 0 ? "" : i + 1 == named.size() ? " and " : ", ", named[i]);
    return out;
}

} // namespace

Result<GyroHeldOut> gyroHeldOut(std::span<const GyroMove> moves, const Vec3& bias,
                                const GyroFitOptions& options) {
    return gyroCrossValidation(moves, bias, options, 2);
}

Result<GyroHeldOut> gyroLeaveOneMoveOut(std::span<const GyroMove> moves, const Vec3& bias,
                                        const GyroFitOptions& options) {
    return gyroCrossValidation(moves, bias, options, moves.size());
}

GyroVerdict judgeGyroFit(const GyroFit& fit, const std::optional<GyroHeldOut>& heldOut,
                         size_t movesToTest, std::string_view between) {
    GyroVerdict verdict;
    // What the moves lack first: a fit along a direction they do not see
    // also wanders without converging.
    if (!fit.undetermined.empty()) {
        const std::string axes = axisList(axesToTurn(fit));
        verdict.text = "not applied: the moves do not determine " + fit.undetermined.front();
        if (!axes.empty())
            // A turn about the vertical leaves gravity where it was: the
            // axis must lie level while the board turns about it.
            verdict.text += fmt::format("; to fit it, turn the board about its {} ax{} between {}, "
                                        "with that axis level",
                                        axes, axes.size() == 1 ? "is" : "es", between);
    } else if (!fit.converged) {
        verdict.text =
            fmt::format("not applied: the fit did not converge in {} iterations", fit.iterations);
    } else if (!heldOut) {
        verdict.text = fmt::format("not applied: {} moves are too few to test the fit on moves it "
                                   "did not use (at least {})",
                                   fit.moves, movesToTest);
    } else {
        verdict.applies = heldOut->rmsErrorDegrees < heldOut->rmsErrorUncorrectedDegrees;
        verdict.text = fmt::format("{}: on moves it did not use it turns gravity {:.2f} degrees "
                                   "wrong (RMS), the gyro uncorrected {:.2f}",
                                   verdict.applies ? "applies" : "not applied",
                                   heldOut->rmsErrorDegrees, heldOut->rmsErrorUncorrectedDegrees);
    }
    return verdict;
}

} // namespace accel::fit
