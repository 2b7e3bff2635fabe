// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/gyro_fit.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace accel::fit {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;
constexpr int kParameters = 9;
// Where each misalignment term sits in T, in the parameter vector's order.
constexpr std::array<std::array<int, 2>, 6> kOffDiagonal{
    {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}}};
constexpr std::array<char, 3> kAxisNames{'x', 'y', 'z'};

// x = [T01 T02 T10 T12 T20 T21 kx ky kz]
GyroModel modelFrom(const Eigen::VectorXd& x, const Vec3& bias) {
    GyroModel model;
    for (size_t i = 0; i < kOffDiagonal.size(); ++i)
        model.misalignment(kOffDiagonal[i][0], kOffDiagonal[i][1]) = x(Eigen::Index(i));
    model.scale = x.tail<3>();
    model.bias = bias;
    return model;
}

Eigen::VectorXd identityParameters() {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(kParameters);
    x.tail<3>().setOnes();
    return x;
}

// The residual R^T g0 - g1 of one move, unit vectors.
Vec3 moveResidual(const GyroModel& model, const GyroMove& move) {
    const Mat3 rotation = integrateMove(model, move);
    return rotation.transpose() * move.gravityBefore.normalized() - move.gravityAfter.normalized();
}

struct MovesFunctor {
    using Scalar = double;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;

    std::span<const GyroMove> moves;
    Vec3 bias;

    int inputs() const { return kParameters; }
    int values() const { return int(3 * moves.size()); }
    int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& residuals) const {
        const GyroModel model = modelFrom(x, bias);
        for (size_t k = 0; k < moves.size(); ++k)
            residuals.segment<3>(Eigen::Index(3 * k)) = moveResidual(model, moves[k]);
        return 0;
    }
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

    MovesFunctor functor{moves, bias};
    Eigen::NumericalDiff<MovesFunctor, Eigen::Central> numeric(functor);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<MovesFunctor, Eigen::Central>> solver(numeric);
    solver.parameters.maxfev = options.maxIterations * (2 * kParameters + 1);
    solver.parameters.xtol = 1e-10;
    solver.parameters.ftol = 1e-12;
    Eigen::VectorXd x = identityParameters();
    const Eigen::LevenbergMarquardtSpace::Status status = solver.minimize(x);

    GyroFit fit;
    fit.model = modelFrom(x, bias);
    fit.moves = moves.size();
    fit.iterations = int(solver.iter);
    fit.converged = status == Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall ||
                    status == Eigen::LevenbergMarquardtSpace::RelativeErrorTooSmall ||
                    status == Eigen::LevenbergMarquardtSpace::RelativeErrorAndReductionTooSmall ||
                    status == Eigen::LevenbergMarquardtSpace::CosinusTooSmall;
    fit.rotationDegrees = rotationPerAxisDegrees(moves);
    fit.rmsErrorDegrees = rmsErrorDegrees(fit.model, moves);
    fit.rmsErrorUncorrectedDegrees = rmsErrorDegrees(modelFrom(identityParameters(), bias), moves);
    if (!x.allFinite())
        return fail(ErrorKind::Rejected, "the gyroscope fit diverged");

    // Standard errors from the Jacobian at the solution: s^2 (J^T J)^-1,
    // s^2 the residual variance (each move gives two independent equations:
    // its residual is nearly perpendicular to g1).
    Eigen::VectorXd residuals(functor.values());
    functor(x, residuals);
    Eigen::MatrixXd jacobian(functor.values(), kParameters);
    numeric.df(x, jacobian);
    const double dof = std::max(1.0, 2.0 * double(moves.size()) - kParameters);
    const double variance = residuals.squaredNorm() / dof;
    const Eigen::MatrixXd information = jacobian.transpose() * jacobian;
    Eigen::VectorXd stderrs(kParameters);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(information, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd singular = svd.singularValues();
    const double floor = singular(0) * 1e-12;
    Eigen::VectorXd inverse = singular.unaryExpr([&](double s) { return s > floor ? 1 / s : 0.0; });
    const Eigen::MatrixXd covariance =
        variance * svd.matrixV() * inverse.asDiagonal() * svd.matrixV().transpose();
    for (int l = 0; l < kParameters; ++l)
        // A direction the moves do not see at all has no finite error.
        stderrs(l) = std::sqrt(std::max(0.0, covariance(l, l)));
    const bool singularDirection = (singular.array() <= floor).any();
    for (size_t i = 0; i < 6; ++i)
        fit.misalignmentStderr[i] = stderrs(Eigen::Index(i));
    fit.scaleStderr = stderrs.tail<3>();

    for (int a = 0; a < 3; ++a)
        if (singularDirection || fit.scaleStderr(a) > options.maxScaleStderr)
            fit.undetermined.push_back(fmt::format(
                "the scale of {} (+-{:.2g} %): the moves turn the board about {} by {:.0f} degrees "
                "in all",
                kAxisNames[size_t(a)], 100 * fit.scaleStderr(a), kAxisNames[size_t(a)],
                fit.rotationDegrees(a)));
    for (size_t i = 0; i < 6; ++i)
        if (singularDirection || fit.misalignmentStderr[i] > options.maxMisalignmentStderr)
            fit.undetermined.push_back(fmt::format(
                "misalignment T{}{} (+-{:.2g} degrees)", kAxisNames[size_t(kOffDiagonal[i][0])],
                kAxisNames[size_t(kOffDiagonal[i][1])], fit.misalignmentStderr[i] * kDegrees));
    fit.determined = fit.converged && fit.undetermined.empty();
    return fit;
}

Result<GyroHeldOut> gyroHeldOut(std::span<const GyroMove> moves, const Vec3& bias,
                                const GyroFitOptions& options) {
    std::array<std::vector<GyroMove>, 2> halves;
    for (size_t k = 0; k < moves.size(); ++k)
        halves[k % 2].push_back(moves[k]);
    GyroHeldOut out;
    double sum = 0, sumUncorrected = 0;
    const GyroModel uncorrected = modelFrom(identityParameters(), bias);
    for (size_t h = 0; h < 2; ++h) {
        auto fit = fitGyro(halves[h], bias, options);
        if (!fit)
            return fail(fit.error(), "held-out check");
        for (const GyroMove& move : halves[1 - h]) {
            const double e = moveErrorDegrees(fit->model, move);
            const double u = moveErrorDegrees(uncorrected, move);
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

} // namespace accel::fit
