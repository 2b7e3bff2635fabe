// SPDX-License-Identifier: LGPL-2.1-or-later
#include "support/pose_designs.h"

#include <cmath>
#include <numbers>

namespace accel::test {

std::vector<Vec3> sixFaces() {
    return {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
            -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
}

std::vector<Vec3> nominalDesign(unsigned count, double tiltDeg) {
    const double t = tiltDeg * std::numbers::pi / 180.0;
    const double c = std::cos(t);
    const double s = std::sin(t);
    std::vector<Vec3> design = sixFaces();
    switch (count) {
    case 9:
        // One tilt in each coordinate plane, each away from a different face.
        design.push_back(Vec3(s, 0, c));  // z-up, tilted toward +x (x-z plane)
        design.push_back(Vec3(0, -c, s)); // y-down, tilted toward +z (y-z plane)
        design.push_back(Vec3(-c, s, 0)); // x-down, tilted toward +y (x-y plane)
        return design;
    case 12:
        design.push_back(Vec3(s, 0, c));
        design.push_back(Vec3(-c, 0, -s));
        design.push_back(Vec3(0, -c, s));
        design.push_back(Vec3(0, s, -c));
        design.push_back(Vec3(-c, s, 0));
        design.push_back(Vec3(s, c, 0));
        return design;
    case 18: {
        const double h = std::sqrt(0.5);
        for (const double a : {h, -h}) {
            for (const double b : {h, -h}) {
                design.push_back(Vec3(a, b, 0));
                design.push_back(Vec3(a, 0, b));
                design.push_back(Vec3(0, a, b));
            }
        }
        return design;
    }
    default:
        return {};
    }
}

} // namespace accel::test
