// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>

#include "fit/model.h"
#include "sensor/reading.h"
#include "sensor/sample.h"

namespace accel {

/*
 * From a driver sample to a reading, the one place where it happens:
 * V = counts x in_accel_scale, A = S (V - O), and, when asked for, the
 * driver's in_accel_mount_matrix applied on top (it rotates the sensor's
 * frame into the board's; the calibration itself is in the sensor's frame).
 */
struct Correction {
    double scale = 0; // in_accel_scale, m/s^2 per count
    CalibrationModel model;
    // Row-major, as the driver's attribute lists it; applied only when set.
    const std::array<double, 9>* mountMatrix = nullptr;

    Reading apply(const Sample& sample, uint64_t seq) const;
};

} // namespace accel
