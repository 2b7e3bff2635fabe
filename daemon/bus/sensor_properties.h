// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <systemd/sd-bus.h>

#include "bus/calibrator_controller.h"

namespace accel {

// Everything the Sensor interface's properties show, as the daemon pushed it.
struct SensorState {
    SensorStatus status;
    CalibrationStatus calibration;
    DriftStatus drift;
    double temperatureC = std::numeric_limits<double>::quiet_NaN(); // as announced
};

// A property's value, one alternative per D-Bus type the interface uses
// ("s", "d", "b", "u", "t", "ad").  An array points into the state it was
// read from.
using PropertyValue =
    std::variant<std::string, double, bool, uint32_t, uint64_t, std::span<const double>>;

/*
 * The Sensor interface's properties, each said once, as timedated says its
 * own in one vtable with an offsetof table: the name, the D-Bus signature
 * and how to read the value from the state.  The vtable, the getter and the
 * PropertiesChanged diff are all made from this table, so a new property is
 * one row (and a line of conf/io.accelcal.Calibrator1.xml).  Strings come
 * out made safe for a terminal and for D-Bus (control characters escaped,
 * invalid UTF-8 replaced): a CalibrationError quotes a file that anyone may
 * have written, and busctl prints it as it comes.
 */
struct SensorProperty {
    const char* name;
    const char* signature;
    PropertyValue (*read)(const SensorState& state);
};

std::span<const SensorProperty> sensorProperties();
const SensorProperty* findSensorProperty(std::string_view name);

// Appends `value` to a property reply (or a variant being built).
int appendPropertyValue(sd_bus_message* reply, const PropertyValue& value);

// The names of the properties whose values differ between the two states,
// in table order; NaN (unknown) equals NaN: "still unknown" is no change.
std::vector<const char*> changedSensorProperties(const SensorState& before,
                                                 const SensorState& after);

// Text from outside as a property string: control characters escaped
// (base/text_escape.h) and bytes that are not UTF-8 replaced by U+FFFD,
// which D-Bus would refuse.
std::string busSafeText(std::string_view text);

} // namespace accel
