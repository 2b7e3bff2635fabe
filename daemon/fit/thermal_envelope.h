// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "fit/gravity.h"
#include "fit/model.h"

namespace accel {

/*
 * What a chip's datasheet allows its zero-g offset to move by with
 * temperature: a thermal model whose correction exceeds this anywhere it is
 * applied claims more drift than the part can have, so it is refused (issue
 * 26).  One row per chip, each with its source.
 */
struct ThermalEnvelope {
    std::string_view chip;
    // Largest offset change, m/s^2 per axis, over fromC..toC.
    Vec3 maxOffsetChange = Vec3::Zero();
    double fromC = 0;
    double toC = 0;
    std::string_view source;
};

// The table.  The MPU6050 is the part accelcald drives; its datasheet gives
// the zero-g level change over 0..70 degC.
inline const ThermalEnvelope kThermalEnvelopes[] = {
    {"mpu6050", Vec3(35 * kMilliG, 35 * kMilliG, 60 * kMilliG), 0, 70,
     "MPU-6000/6050 Product Specification PS-MPU-6000A-00 rev 3.4, section 6.2: zero-g "
     "output change over 0..70 degC, +-35 mg X/Y, +-60 mg Z"},
};

/*
 * The row of `device` (an IIO name such as "mpu6050", case as given); the
 * MPU6050's when the device is unknown: it is the only part the daemon
 * drives, and its row is the one any thermal model is held to.
 */
const ThermalEnvelope& thermalEnvelopeFor(std::string_view device);

} // namespace accel
