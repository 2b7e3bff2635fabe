// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>

#include "base/result.h"

namespace accel {

/*
 * One value of an a{sv} options dictionary, decoded from its variant but
 * still carrying the D-Bus signature it came with, so that validation can
 * name wrong types ("option 'poses' must be an unsigned integer, not 's'").
 */
struct OptionValue {
    std::string signature;
    std::variant<std::monostate, bool, int64_t, uint64_t, double, std::string> value;
};
using OptionMap = std::map<std::string, OptionValue>;

// Wizard.Start(a{sv}) options, validated.
struct StartRequest {
    unsigned poses = 9;
    std::optional<double> secondsPerPose;
    std::optional<double> gravity;  // m/s^2
    std::optional<double> latitude; // degrees
    std::optional<double> altitude; // metres
    std::optional<bool> autoCapture;
};

// Accepted ranges, also in docs/dbus-api.md.
// Below a second the still detector (capture/still_detector.h) cannot find
// a still window, and every pose would be rejected at Fit.
inline constexpr double kMinSecondsPerPose = 1.0;
inline constexpr double kMaxSecondsPerPose = 120;
inline constexpr double kMinGravity = 9.0; // as accelcald.conf accepts (store/daemon_config)
inline constexpr double kMaxGravity = 10.5;
inline constexpr double kMinAltitude = -500;
inline constexpr double kMaxAltitude = 10000;

/*
 * Validates Start's options: known keys only, the right types, values in
 * range, no contradictions (g together with latitude/altitude).  Fails with
 * -EINVAL and a message that names the option.
 */
Result<StartRequest> parseStartOptions(const OptionMap& options);

} // namespace accel
