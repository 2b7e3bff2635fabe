// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>

#include "fit/gravity.h"
#include "wizard/calibration_wizard.h"

namespace accel {

// What a caller asks of a new session (Wizard.Start's options, validated).
struct StartRequest {
    unsigned poses = 9;
    std::optional<double> secondsPerPose;
    GravitySetting gravity; // unambiguous: a value or a location (start_options.cpp)
    std::optional<bool> autoCapture;
    bool anyOrder = false; // order "any": whichever pose still to do (WizardOptions)
};

// Accepted ranges, also in docs/dbus-api.md.
// Below a second the still detector (capture/still_detector.h) cannot find
// a still window, and every pose would be rejected at Fit.
inline constexpr double kMinSecondsPerPose = 1.0;
inline constexpr double kMaxSecondsPerPose = 120;
// g, latitude and altitude have one rule for every caller: fit/gravity.h.

// Where a session takes g from when its request does not say (the daemon's config).
struct SessionDefaults {
    GravitySetting gravity;
};

// The device a session calibrates, as the sensor runs it now.
struct SessionDevice {
    std::string name;
    double scale = 0;     // m/s^2 per count
    double rateHz = 0;    // as the driver runs
    double gyroScale = 0; // in_anglvel_scale, rad/s per count; 0: no gyro
};

/*
 * The wizard's options for `request` on `device`: what the request gives,
 * else the defaults.  Gravity comes as a whole from one or the other (a g
 * in the request overrides a configured latitude, and the reverse).
 */
WizardOptions resolveStartRequest(const StartRequest& request, const SessionDefaults& defaults,
                                  const SessionDevice& device);

} // namespace accel
