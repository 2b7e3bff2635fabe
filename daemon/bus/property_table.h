// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <systemd/sd-bus.h>

namespace accel {

// A property's value, one alternative per D-Bus type the interfaces use
// ("s", "d", "b", "u", "t", "ad").  An array points into the state it was
// read from.
using PropertyValue =
    std::variant<std::string, double, bool, uint32_t, uint64_t, std::span<const double>>;

/*
 * One row of an interface's property table: the name, the D-Bus signature
 * and how to read the value from what the interface shows (its State).  Each
 * interface says each property once, as timedated says its own in one
 * vtable with an offsetof table: the vtable, the getter and the
 * PropertiesChanged diff are all made from the rows below, so a new
 * property is one row (and a line of conf/io.accelcal.Calibrator1.xml).
 * Tables: bus/sensor_properties.cpp, bus/wizard_properties.cpp.
 */
template <typename State>
struct PropertyRow {
    const char* name;
    const char* signature;
    PropertyValue (*read)(const State& state);
};

// Appends `value` to a property reply (or a variant being built).
int appendPropertyValue(sd_bus_message* reply, const PropertyValue& value);

// Whether a PropertiesChanged would say nothing new: NaN (unknown) equals
// NaN, so "still unknown" is no change.
bool samePropertyValue(const PropertyValue& a, const PropertyValue& b);

// Text from outside as a property string: control characters escaped
// (base/text_escape.h) and bytes that are not UTF-8 replaced by U+FFFD,
// which D-Bus would refuse.  Every string row goes through it: a
// CalibrationError or a LastError quotes a file that anyone may have
// written, and busctl prints it as it comes.
std::string busSafeText(std::string_view text);

template <typename State>
const PropertyRow<State>* findProperty(std::span<const PropertyRow<State>> rows,
                                       std::string_view name) {
    for (const PropertyRow<State>& row : rows)
        if (name == row.name)
            return &row;
    return nullptr;
}

// The names of the properties whose values differ between the two states,
// in table order.
template <typename State>
std::vector<const char*> changedProperties(std::span<const PropertyRow<State>> rows,
                                           const State& before, const State& after) {
    std::vector<const char*> changed;
    for (const PropertyRow<State>& row : rows)
        if (!samePropertyValue(row.read(before), row.read(after)))
            changed.push_back(row.name);
    return changed;
}

// An interface's vtable: one property per row, each announced by
// PropertiesChanged and read through `getter`, then `members` (its methods
// and signals).
template <typename State>
std::vector<sd_bus_vtable> propertyVtable(std::span<const PropertyRow<State>> rows,
                                          sd_bus_property_get_t getter,
                                          std::span<const sd_bus_vtable> members) {
    std::vector<sd_bus_vtable> v;
    v.push_back(SD_BUS_VTABLE_START(0));
    for (const PropertyRow<State>& row : rows)
        v.push_back(SD_BUS_PROPERTY(row.name, row.signature, getter, 0,
                                    SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE));
    v.insert(v.end(), members.begin(), members.end());
    v.push_back(SD_BUS_VTABLE_END);
    return v;
}

// A Get answered from the table: the row's value in `state`, or
// UnknownProperty.
template <typename State>
int appendTableProperty(std::span<const PropertyRow<State>> rows, const State& state,
                        const char* property, sd_bus_message* reply, sd_bus_error* error) {
    const PropertyRow<State>* row = findProperty(rows, property);
    if (!row)
        return sd_bus_error_setf(error, SD_BUS_ERROR_UNKNOWN_PROPERTY, "Unknown property %s",
                                 property);
    return appendPropertyValue(reply, row->read(state));
}

} // namespace accel
