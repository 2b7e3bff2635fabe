// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <string>

#include "capture/calibrate.h"
#include "store/calibration_store.h"

namespace accel {

/*
 * The store's record of an accepted fit: the model, the scale and g it was
 * made at, the device, the method, and the metrics that say how good it is.
 * Time and id come from the caller, so that the record is a pure function
 * of its inputs.
 */
CalibrationRecord makeCalibrationRecord(const CalibrationReport& report, const std::string& device,
                                        int64_t createdAtUs, std::string id);

} // namespace accel
