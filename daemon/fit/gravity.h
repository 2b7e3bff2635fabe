// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>

#include "base/result.h"
#include "base/units.h" // kStandardGravity, kMilliG

namespace accel {

/*
 * Local normal gravity (m/s^2) at a geodetic latitude (degrees) and height
 * above the ellipsoid (metres): the WGS-84 Somigliana formula with the
 * WGS-84 second-order height correction.
 */
double normalGravity(double latitudeDeg, double altitudeM);

/*
 * The one rule for local g, used by accelcald.conf, Wizard.Start, the wizard
 * and calib-wizard.  Gravity on the Earth's surface lies between about 9.76
 * (high mountains near the equator) and 9.834 m/s^2 (the poles), 9.75 at
 * 10 km; the range leaves a margin and still catches g given in the wrong
 * unit or a typo (9.5, 98.1).  A range wider here than in the fit is how
 * "gravity = 9.5 starts fine and then every Start fails" happened.
 */
inline constexpr double kMinLocalGravity = 9.7;
inline constexpr double kMaxLocalGravity = 9.9;
inline constexpr double kMinLatitudeDeg = -90;
inline constexpr double kMaxLatitudeDeg = 90;
inline constexpr double kMinAltitudeM = -500; // m: the Dead Sea shore is -430
inline constexpr double kMaxAltitudeM = 10000;

/*
 * Local g, m/s^2: a given value, or computed from latitude and altitude.
 * Only a checked value can be held.  Errors are InvalidArgs with a sentence
 * that names the range; callers prefix the setting's name.
 */
class Gravity {
public:
    enum class Source { Value, Location };

    static Result<Gravity> fromValue(double metresPerSecond2);
    static Result<Gravity> fromLocation(double latitudeDeg, double altitudeM = 0);
    static Result<void> checkValue(double metresPerSecond2);
    static Result<void> checkLatitude(double degrees);
    static Result<void> checkAltitude(double metres);

    double value() const { return value_; }
    Source source() const { return source_; }

private:
    Gravity(double value, Source source) : value_(value), source_(source) {}

    double value_;
    Source source_;
};

/*
 * What a user gave for local g, before it is checked: a value, or a
 * latitude with an optional altitude, or nothing.  One such setting travels
 * from accelcald.conf, Wizard.Start and the command line to the fit, and
 * each place that needs the number resolves it by the rule above.  Inputs
 * that must not be ambiguous (Start, the command line) refuse a value
 * together with a location where they are parsed; accelcald.conf documents
 * that the value wins.
 */
struct GravitySetting {
    std::optional<double> value;       // m/s^2
    std::optional<double> latitudeDeg; // degrees north, for WGS-84 normal gravity
    std::optional<double> altitudeM;   // metres above the ellipsoid; 0 with a latitude alone

    bool given() const { return value || latitudeDeg; }
    /*
     * The checked g: from the value when there is one, else from the
     * location; nullopt when neither is given (an altitude alone is only
     * checked).
     */
    Result<std::optional<Gravity>> resolve() const;
    bool operator==(const GravitySetting&) const = default;
};

} // namespace accel
