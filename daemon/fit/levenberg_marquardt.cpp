// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/levenberg_marquardt.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "fit/residual.h"

namespace accel::fit {

namespace {

constexpr double kArmijo = 1e-4;       // sufficient decrease: cost falls by >= 1e-4 of the model's
constexpr double kMinAlpha = 1.0 / 16; // shorter steps mean the model is poor: damp instead
constexpr double kMinDamping = 1e-6;
constexpr double kMaxDamping = 1e12;
constexpr int kMaxDampingSteps = 24;

bool isSmall(const ModelParameters& step, const ModelParameters& x, double tolerance) {
    return (step.array().abs() < tolerance * (x.array().abs() + 1.0)).all();
}

// The readings' problem of refine(), in the parameters of toParameters().
class PoseReadingsProblem final : public NineParameterProblem {
public:
    explicit PoseReadingsProblem(std::span<const Vec3> u) : u_(u) {}
    NormalEquations normalEquations(const ModelParameters& x) const override {
        return fit::normalEquations(fromParameters(x), u_);
    }
    double cost(const ModelParameters& x) const override {
        return fit::cost(fromParameters(x), u_);
    }

private:
    std::span<const Vec3> u_;
};

} // namespace

MinimiseResult minimise(const NineParameterProblem& problem, const ModelParameters& start,
                        const RefineOptions& options) {
    MinimiseResult result;
    ModelParameters x = start;
    double damping = 0;

    while (result.iterations < options.maxIterations) {
        const NormalEquations equations = problem.normalEquations(x);
        ++result.iterations;

        bool stepped = false;
        for (int attempt = 0; attempt < kMaxDampingSteps && !stepped; ++attempt) {
            Hessian h = equations.jtj;
            // Marquardt's scaling by diag(J^T J) keeps the damping unit-free.
            h.diagonal() += damping * equations.jtj.diagonal();
            const Eigen::LDLT<Hessian> ldlt(h);
            const ModelParameters step = ldlt.solve(-equations.jtr);

            if (ldlt.info() == Eigen::Success && step.allFinite()) {
                // Only the undamped step measures the distance to the minimum;
                // a damped one is short because of the damping.
                if (damping == 0 && isSmall(step, x, options.tolerance)) {
                    // At the minimum to the requested precision.  Keep the
                    // last, tiny step unless rounding makes it an increase.
                    const ModelParameters next = x + step;
                    if (problem.cost(next) <= equations.cost)
                        x = next;
                    result.x = x;
                    result.converged = true;
                    return result;
                }

                // Directional derivative of the cost r^T r along the step.
                const double slope = 2 * equations.jtr.dot(step);
                for (double alpha = 1; alpha >= kMinAlpha && slope < 0; alpha /= 2) {
                    const ModelParameters next = x + alpha * step;
                    const double nextCost = problem.cost(next);
                    if (std::isfinite(nextCost) &&
                        nextCost <= equations.cost + kArmijo * alpha * slope) {
                        x = next;
                        stepped = true;
                        result.shortenedSteps += alpha < 1;
                        result.dampedSteps += damping > 0;
                        // The model's decrease: -(2 alpha J^T r.dx + alpha^2 |J dx|^2).
                        const double predicted =
                            -alpha * (slope + alpha * step.dot(equations.jtj * step));
                        const double limit = options.costTolerance * equations.cost;
                        if (options.costTolerance > 0 && equations.cost - nextCost <= limit &&
                            predicted <= limit) {
                            result.x = x;
                            result.converged = true;
                            return result;
                        }
                        break;
                    }
                }
            }

            if (stepped) {
                damping = damping / 10 < kMinDamping ? 0 : damping / 10;
            } else {
                damping = damping == 0 ? kMinDamping : damping * 10;
                if (damping > kMaxDamping)
                    break;
            }
        }

        if (!stepped)
            break; // no direction decreases the cost: stuck, not converged
    }

    result.x = x;
    return result;
}

RefineResult refine(std::span<const Vec3> u, const CalibrationModel& start,
                    const RefineOptions& options) {
    const MinimiseResult solved = minimise(PoseReadingsProblem(u), toParameters(start), options);
    RefineResult result;
    result.model = fromParameters(solved.x);
    result.iterations = solved.iterations;
    result.converged = solved.converged;
    result.shortenedSteps = solved.shortenedSteps;
    result.dampedSteps = solved.dampedSteps;
    return result;
}

} // namespace accel::fit
