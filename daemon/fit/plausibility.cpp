// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/plausibility.h"

#include <cmath>

#include <fmt/format.h>

#include "base/units.h"
#include "fit/gravity.h"

namespace accel {

namespace {

/*
 * Adds one finding: a rejection past the hard limit, a warning past the
 * datasheet's tolerance.  The hard limits are several datasheet tolerances
 * wide on purpose: a weakly observed cross term on a real board (the
 * MPU6050 recording's Sxy is -5.9 %) is a reason to look, not to throw the
 * calibration away, while 10 % (or 0.25 g) means a wrong full-scale
 * setting, a unit mix-up or a sensor that moved during capture.
 */
void grade(Plausibility& result, double value, double warn, double reject,
           const std::string& what) {
    if (std::abs(value) > reject)
        result.rejections.push_back(what);
    else if (std::abs(value) > warn)
        result.warnings.push_back(what);
}

} // namespace

Plausibility checkPlausible(const CalibrationModel& model) {
    return checkPlausible(model, PlausibilityLimits{});
}

Plausibility checkPlausible(const CalibrationModel& model, const PlausibilityLimits& limits) {
    Plausibility result;
    if (!isFinite(model)) {
        result.rejections.push_back("The calibration contains non-finite numbers");
        return result;
    }
    if (!isSymmetricPositiveDefinite(model.S)) {
        result.rejections.push_back("The matrix S is not symmetric positive definite");
        return result;
    }

    for (int i = 0; i < 3; ++i) {
        // S_ii ~ 1 / sensitivity_i: a 3 % sensitivity error is a ~3 % change in S_ii.
        const double scaleError = model.S(i, i) - 1.0;
        grade(result, scaleError, limits.scaleWarn, limits.scaleReject,
              fmt::format("Scale factor S{0}{0} = {1:.4f} is {2:+.1f} % from nominal "
                          "(datasheet +-{3:.0f} %)",
                          kAxisName[i], model.S(i, i), 100 * scaleError, 100 * limits.scaleWarn));
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = i + 1; j < 3; ++j) {
            const double cross = model.S(i, j) / std::sqrt(model.S(i, i) * model.S(j, j));
            grade(result, cross, limits.crossAxisWarn, limits.crossAxisReject,
                  fmt::format("Cross-axis term S{}{} is {:+.1f} % (datasheet +-{:.0f} %)",
                              kAxisName[i], kAxisName[j], 100 * cross, 100 * limits.crossAxisWarn));
        }
    }
    for (int i = 0; i < 3; ++i) {
        grade(result, model.O[i], limits.offsetWarn, limits.offsetReject,
              fmt::format("Offset O{} = {:.4f} m/s^2 ({:+.0f} mg) exceeds +-{:.0f} mg",
                          kAxisName[i], model.O[i], model.O[i] / kMilliG,
                          limits.offsetWarn / kMilliG));
    }
    return result;
}

} // namespace accel
