// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/leave_one_out.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "fit/residual.h"

namespace accel::fit {

std::optional<LeaveOneOut> leaveOneOut(std::span<const Vec3> u, const CalibrationModel& solution,
                                       const RefineOptions& options) {
    if (u.size() <= 9)
        return std::nullopt;

    LeaveOneOut estimate;
    std::vector<Vec3> rest;
    rest.reserve(u.size() - 1);
    double sum = 0;
    for (size_t k = 0; k < u.size(); ++k) {
        rest.clear();
        for (size_t j = 0; j < u.size(); ++j) {
            if (j != k)
                rest.push_back(u[j]);
        }
        const RefineResult refit = refine(rest, solution, options);
        const double prediction = std::abs(residual(refit.model, u[k]));
        if (!std::isfinite(prediction))
            return std::nullopt;
        sum += prediction * prediction;
        estimate.max = std::max(estimate.max, prediction);
    }
    estimate.rms = std::sqrt(sum / static_cast<double>(u.size()));
    return estimate;
}

} // namespace accel::fit
