// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/thermal_envelope.h"

namespace accel {

const ThermalEnvelope& thermalEnvelopeFor(std::string_view device) {
    for (const ThermalEnvelope& envelope : kThermalEnvelopes)
        if (envelope.chip == device)
            return envelope;
    return kThermalEnvelopes[0];
}

} // namespace accel
