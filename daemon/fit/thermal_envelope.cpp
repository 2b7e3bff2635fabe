// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/thermal_envelope.h"

namespace accel {

const ThermalEnvelope& thermalEnvelopeFor(std::string_view device, ThermalSensor sensor) {
    const ThermalEnvelope* fallback = nullptr;
    for (const ThermalEnvelope& envelope : kThermalEnvelopes) {
        if (envelope.sensor != sensor)
            continue;
        if (envelope.chip == device)
            return envelope;
        if (!fallback && envelope.chip == "mpu6050")
            fallback = &envelope;
    }
    return *fallback;
}

} // namespace accel
