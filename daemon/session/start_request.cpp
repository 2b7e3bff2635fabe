// SPDX-License-Identifier: LGPL-2.1-or-later
#include "session/start_request.h"

namespace accel {

WizardOptions resolveStartRequest(const StartRequest& request, const SessionDefaults& defaults,
                                  const SessionDevice& device) {
    WizardOptions options;
    options.poses = request.poses;
    if (request.secondsPerPose)
        options.secondsPerPose = *request.secondsPerPose;
    if (request.autoCapture)
        options.autoCapture = *request.autoCapture;
    options.anyOrder = request.anyOrder;
    options.gravity = request.gravity.given() ? request.gravity : defaults.gravity;
    options.scale = device.scale;
    options.rateHz = device.rateHz;
    options.device = device.name;
    return options;
}

} // namespace accel
