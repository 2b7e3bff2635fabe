// SPDX-License-Identifier: LGPL-2.1-or-later
#include "support/held_out.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace accel::test {

std::vector<Vec3> randomOrientations(size_t count, uint64_t seed) {
    // Normalised Gaussian vectors are uniform on the sphere.
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    std::vector<Vec3> directions;
    directions.reserve(count);
    while (directions.size() < count) {
        // One draw per statement: the order of evaluation of function
        // arguments is unspecified (GCC goes right to left on x86-64, left to
        // right on ARM), so Vec3(normal(rng), ...) gave each architecture
        // other directions.  z first keeps the x86-64 sequence.
        const double z = normal(rng);
        const double y = normal(rng);
        const double x = normal(rng);
        const Vec3 v(x, y, z);
        if (v.norm() > 1e-9)
            directions.push_back(v.normalized());
    }
    return directions;
}

HeldOutError heldOutError(const CalibrationModel& model, const SimulatedMpu6050& sensor,
                          std::span<const Vec3> directions) {
    // A copy of the sensor supplies the later power cycles' offset jumps
    // without disturbing the original's stream; reseeded so that the jumps
    // do not repeat the calibration poses' jumps.
    SensorOptions options = sensor.options();
    options.seed = sensor.options().seed ^ 0x9e3779b97f4a7c15ull;
    SimulatedMpu6050 later(options);

    const double g = sensor.options().gravity;
    HeldOutError error;
    double sum = 0;
    for (const Vec3& direction : directions) {
        const Vec3 reading =
            sensor.expectedReading(direction.normalized() * g, later.drawOffsetJump());
        const double e = std::abs(model.correct(reading).norm() - g) / kMg;
        sum += e * e;
        error.maxMg = std::max(error.maxMg, e);
    }
    if (!directions.empty())
        error.rmsMg = std::sqrt(sum / static_cast<double>(directions.size()));
    return error;
}

double median(std::vector<double> values) {
    if (values.empty())
        return 0;
    const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), middle, values.end());
    if (values.size() % 2 == 1)
        return *middle;
    return (*middle + *std::max_element(values.begin(), middle)) / 2;
}

} // namespace accel::test
