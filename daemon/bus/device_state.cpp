// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/device_state.h"

namespace accel {

std::string_view deviceStateName(DeviceState state) {
    switch (state) {
    case DeviceState::NoDevice:
        return "no-device";
    case DeviceState::Error:
        return "error";
    case DeviceState::WaitingForSamples:
        return "waiting-for-samples";
    case DeviceState::Streaming:
        return "streaming";
    case DeviceState::Idle:
        return "idle";
    }
    return "error"; // unreachable: -Wswitch names a missing case
}

bool deviceOpen(DeviceState state) {
    return state == DeviceState::Streaming || state == DeviceState::Idle ||
           state == DeviceState::WaitingForSamples;
}

} // namespace accel
