// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <vector>

#include "fit/gravity.h"
#include "fit/model.h"

namespace accel {

/*
 * How a fitted model compares with the MPU6050 datasheet (sensitivity
 * tolerance +-3 %, cross-axis +-2 %, board-level offset +-50 mg).  Slightly
 * outside: a warning (real boards do this, and weakly observed cross terms
 * scatter).  Far outside, or S not positive definite, or non-finite: a
 * rejection.  Each entry is a sentence for people.
 */
struct Plausibility {
    std::vector<std::string> rejections;
    std::vector<std::string> warnings;

    bool ok() const { return rejections.empty(); }
};

// Limits, as fractions (scale, cross-axis) and m/s^2 (offset).
struct PlausibilityLimits {
    double scaleWarn = 0.03;
    double scaleReject = 0.10;
    double crossAxisWarn = 0.02;
    double crossAxisReject = 0.10;
    double offsetWarn = 0.050 * kStandardGravity;
    double offsetReject = 0.250 * kStandardGravity;
};

Plausibility checkPlausible(const CalibrationModel& model);
Plausibility checkPlausible(const CalibrationModel& model, const PlausibilityLimits& limits);

} // namespace accel
