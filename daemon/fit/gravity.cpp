// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/gravity.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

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

namespace accel {

Result<void> Gravity::checkValue(double g) {
    if (!(g >= kMinLocalGravity && g <= kMaxLocalGravity))
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("{} m/s^2 is not a local gravity on Earth ({}-{} m/s^2; "
                                "give m/s^2, not g)",
                                g, kMinLocalGravity, kMaxLocalGravity));
    return {};
}

Result<void> Gravity::checkLatitude(double degrees) {
    if (!(degrees >= kMinLatitudeDeg && degrees <= kMaxLatitudeDeg))
        return fail(ErrorKind::InvalidArgs, fmt::format("latitude {} is not {} to {} degrees",
                                                        degrees, kMinLatitudeDeg, kMaxLatitudeDeg));
    return {};
}

Result<void> Gravity::checkAltitude(double metres) {
    if (!(metres >= kMinAltitudeM && metres <= kMaxAltitudeM))
        return fail(ErrorKind::InvalidArgs, fmt::format("altitude {} is not {} to {} m", metres,
                                                        kMinAltitudeM, kMaxAltitudeM));
    return {};
}

Result<Gravity> Gravity::fromValue(double g) {
    if (auto ok = checkValue(g); !ok)
        return std::unexpected(ok.error());
    return Gravity(g, Source::Value);
}

Result<Gravity> Gravity::fromLocation(double latitudeDeg, double altitudeM) {
    if (auto ok = checkLatitude(latitudeDeg); !ok)
        return std::unexpected(ok.error());
    if (auto ok = checkAltitude(altitudeM); !ok)
        return std::unexpected(ok.error());
    const double g = normalGravity(latitudeDeg, altitudeM);
    if (auto ok = checkValue(g); !ok)
        return std::unexpected(ok.error());
    return Gravity(g, Source::Location);
}

Result<std::optional<Gravity>> GravitySetting::resolve() const {
    if (value) {
        auto g = Gravity::fromValue(*value);
        if (!g)
            return std::unexpected(g.error());
        return std::optional(*g);
    }
    if (latitudeDeg) {
        auto g = Gravity::fromLocation(*latitudeDeg, altitudeM.value_or(0));
        if (!g)
            return std::unexpected(g.error());
        return std::optional(*g);
    }
    if (altitudeM)
        if (auto ok = Gravity::checkAltitude(*altitudeM); !ok)
            return std::unexpected(ok.error());
    return std::optional<Gravity>();
}

} // namespace accel
