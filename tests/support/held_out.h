// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/units.h"
#include "fit/model.h"
#include "support/simulated_mpu6050.h"

namespace accel::test {

constexpr double kMg = kMilliG; // m/s^2 per mg

// count unit vectors uniformly distributed on the sphere, from the seed.
std::vector<Vec3> randomOrientations(size_t count, uint64_t seed);

struct HeldOutError {
    double rmsMg = 0;
    double maxMg = 0;
};

/*
 * The calibration error the user meets: | |S (V - O)| - g | at orientations
 * the fit never saw, on the sensor's noise-free response (nonlinearity
 * included), in mg.  With offset jumps configured, each orientation gets a
 * fresh jump, as a later power cycle would (drawn from a stream seeded by
 * the sensor's seed, so the figure is reproducible).  Never call this with
 * the calibration poses: a nine-pose fit is exact there by construction.
 */
HeldOutError heldOutError(const CalibrationModel& model, const SimulatedMpu6050& sensor,
                          std::span<const Vec3> directions);

// The median of a set of figures (copied; the input is left alone).
double median(std::vector<double> values);

} // namespace accel::test
