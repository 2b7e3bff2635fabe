// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "bus/calibrator_controller.h"
#include "bus/property_table.h"

namespace accel {

// Everything the Sensor interface's properties show, as the daemon pushed it.
struct SensorState {
    SensorStatus status;
    CalibrationStatus calibration;
    DriftStatus drift;
    GyroBiasStatus gyroBias;
    double temperatureC = std::numeric_limits<double>::quiet_NaN(); // as announced
};

/*
 * The Sensor interface's properties (bus/property_table.h): the table is in
 * sensor_properties.cpp, one row each, in the order of
 * conf/io.accelcal.Calibrator1.xml.
 */
using SensorProperty = PropertyRow<SensorState>;

std::span<const SensorProperty> sensorProperties();
const SensorProperty* findSensorProperty(std::string_view name);

// The names of the properties whose values differ between the two states,
// in table order; NaN (unknown) equals NaN: "still unknown" is no change.
std::vector<const char*> changedSensorProperties(const SensorState& before,
                                                 const SensorState& after);

} // namespace accel
