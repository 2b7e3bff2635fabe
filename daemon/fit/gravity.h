// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

namespace accel {

// Standard gravity: only an explicit, warned default; local g differs by up to 0.3 %.
inline constexpr double kStandardGravity = 9.80665;

/*
 * Local normal gravity (m/s^2) at a geodetic latitude (degrees) and height
 * above the ellipsoid (metres): the WGS-84 Somigliana formula with the
 * WGS-84 second-order height correction.
 */
double normalGravity(double latitudeDeg, double altitudeM);

} // namespace accel
