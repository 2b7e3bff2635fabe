// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/gravity.h"

#include <cmath>
#include <numbers>

namespace accel {

namespace {

// WGS-84 defining and derived constants (NIMA TR8350.2, 3rd ed., tables 3.1-3.4).
constexpr double kSemiMajorAxis = 6378137.0;              // a, m
constexpr double kFlattening = 1.0 / 298.257223563;       // f
constexpr double kGravityEquator = 9.7803253359;          // gamma_e, m/s^2
constexpr double kSomiglianaK = 0.00193185265241;         // k = b gamma_p / (a gamma_e) - 1
constexpr double kEccentricitySquared = 0.00669437999013; // e^2
constexpr double kGravityRatio = 0.00344978650684;        // m = w^2 a^2 b / GM

} // namespace

double normalGravity(double latitudeDeg, double altitudeM) {
    const double phi = latitudeDeg * std::numbers::pi / 180.0;
    const double sin2 = std::sin(phi) * std::sin(phi);

    // Somigliana's closed formula: exact normal gravity on the ellipsoid.
    const double surface = kGravityEquator * (1.0 + kSomiglianaK * sin2) /
                           std::sqrt(1.0 - kEccentricitySquared * sin2);

    /*
     * Height above the ellipsoid: TR8350.2 Eq. 4-3, the second-order series.
     * Its linear term is the free-air gradient, about -3.086e-6 m/s^2 per m;
     * the quadratic term matters only above a few kilometres.
     */
    const double h = altitudeM / kSemiMajorAxis;
    const double linear = 2.0 * (1.0 + kFlattening + kGravityRatio - 2.0 * kFlattening * sin2) * h;
    return surface * (1.0 - linear + 3.0 * h * h);
}

} // namespace accel
