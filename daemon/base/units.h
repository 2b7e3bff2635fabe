// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

/*
 * The units and names every part of accelcal speaks in, each spelled once:
 * the daemon, calib-wizard and the tests take them from here.
 */
namespace accel {

// Standard gravity, m/s^2: only an explicit, warned default (fit/gravity.h
// resolves the local g, which differs by up to 0.3 %).
inline constexpr double kStandardGravity = 9.80665;

// One mg in m/s^2: accuracy figures are said in mg of standard gravity.
inline constexpr double kMilliG = kStandardGravity / 1000;

// m/s^2 to mg (of standard gravity).
constexpr double toMilliG(double metresPerSecond2) {
    return metresPerSecond2 / kMilliG;
}

// "1.23 mg": the one text of an acceleration in mg for people.
std::string formatMilliG(double metresPerSecond2);

// The sensor's axes in messages and JSON keys: kAxisName[0] is "x".
inline constexpr const char* kAxisName[3] = {"x", "y", "z"};

// A signed axis as poses name it: axisName(0, +1) = "+X", axisName(2, -1) = "-Z".
std::string axisName(int index, double sign);

// Readings-socket latency, ms, of a client that asks for none
// (accelcald.conf's latency_ms when it sets none).
inline constexpr double kDefaultLatencyMs = 40;

} // namespace accel
