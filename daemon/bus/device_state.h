// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string_view>

namespace accel {

/*
 * The sensor's state (Sensor.State on D-Bus, the socket's DEVICE and HELLO
 * "state", the metrics' gauge).  The daemon decides on the enum; the text
 * exists only in deviceStateName(), so a new state or a renamed one is one
 * edit there and docs/dbus-api.md, and no comparison can misspell it.
 */
enum class DeviceState {
    NoDevice,          // not there (yet): a board without the sensor is normal
    Error,             // there but unusable (the log says why)
    WaitingForSamples, // opened, no sample in yet (issue 26: opened is not streaming)
    Streaming,         // samples flow
    Idle,              // nobody uses the sensor: it is off (idle-timeout)
};

// The name clients see: "no-device", "error", "waiting-for-samples",
// "streaming", "idle".
std::string_view deviceStateName(DeviceState state);

// Opened (whether or not samples flow yet, or off for idling): a session
// may run on it.
bool deviceOpen(DeviceState state);

} // namespace accel
