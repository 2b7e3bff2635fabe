// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/sensor_properties.h"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <type_traits>

#include "base/text_escape.h"

namespace accel {

namespace {

PropertyValue text(const std::string& s) {
    return busSafeText(s);
}

// One row per property, in the order of conf/io.accelcal.Calibrator1.xml.
const SensorProperty kSensorProperties[] = {
    {"Device", "s", [](const SensorState& s) { return text(s.status.device); }},
    {"Uri", "s", [](const SensorState& s) { return text(s.status.uri); }},
    {"State", "s",
     [](const SensorState& s) { return text(std::string(deviceStateName(s.status.state))); }},
    {"SampleRate", "d", [](const SensorState& s) { return PropertyValue(s.status.sampleRate); }},
    {"Scale", "d", [](const SensorState& s) { return PropertyValue(s.status.scale); }},
    {"Calibrated", "b",
     [](const SensorState& s) { return PropertyValue(s.calibration.calibrated); }},
    {"Matrix", "ad",
     [](const SensorState& s) {
         return PropertyValue(std::span<const double>(s.calibration.matrix));
     }},
    {"Offset", "ad",
     [](const SensorState& s) {
         return PropertyValue(std::span<const double>(s.calibration.offset));
     }},
    {"CalibratedAt", "t",
     [](const SensorState& s) { return PropertyValue(s.calibration.calibratedAtUs); }},
    {"Gravity", "d", [](const SensorState& s) { return PropertyValue(s.calibration.gravity); }},
    {"ConfiguredGravity", "d",
     [](const SensorState& s) { return PropertyValue(s.calibration.configuredGravity); }},
    {"GravitySource", "s", [](const SensorState& s) { return text(s.calibration.gravitySource); }},
    {"CalibrationId", "s", [](const SensorState& s) { return text(s.calibration.id); }},
    {"CalibrationError", "s", [](const SensorState& s) { return text(s.calibration.error); }},
    {"ReadingsSocket", "s", [](const SensorState& s) { return text(s.status.readingsSocket); }},
    {"Drift", "d", [](const SensorState& s) { return PropertyValue(s.drift.driftMg); }},
    {"DriftStillPeriods", "u",
     [](const SensorState& s) { return PropertyValue(s.drift.stillPeriods); }},
    {"DriftOrientations", "u",
     [](const SensorState& s) { return PropertyValue(s.drift.orientations); }},
    {"DriftSince", "t", [](const SensorState& s) { return PropertyValue(s.drift.sinceUs); }},
    {"DriftBound", "d", [](const SensorState& s) { return PropertyValue(s.drift.boundMg); }},
    {"DriftAdvice", "s", [](const SensorState& s) { return text(s.drift.advice); }},
    {"Temperature", "d", [](const SensorState& s) { return PropertyValue(s.temperatureC); }},
    {"CalibrationTemperature", "d",
     [](const SensorState& s) { return PropertyValue(s.calibration.temperatureC); }},
};

bool sameDouble(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

bool sameValue(const PropertyValue& a, const PropertyValue& b) {
    if (a.index() != b.index())
        return false;
    return std::visit(
        [&b](const auto& x) {
            using T = std::decay_t<decltype(x)>;
            const T& y = std::get<T>(b);
            if constexpr (std::is_same_v<T, double>)
                return sameDouble(x, y);
            else if constexpr (std::is_same_v<T, std::span<const double>>)
                return std::ranges::equal(x, y, sameDouble);
            else
                return x == y;
        },
        a);
}

// The length of the UTF-8 sequence at `s` (valid, shortest form, no
// surrogates), or 0 when it is not one.
size_t utf8Length(std::string_view s) {
    const auto byte = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
    const unsigned char lead = byte(0);
    size_t length;
    unsigned min;
    if (lead < 0x80)
        return 1;
    if (lead >= 0xc2 && lead <= 0xdf)
        length = 2, min = 0x80;
    else if (lead >= 0xe0 && lead <= 0xef)
        length = 3, min = 0x800;
    else if (lead >= 0xf0 && lead <= 0xf4)
        length = 4, min = 0x10000;
    else
        return 0;
    if (s.size() < length)
        return 0;
    unsigned cp = lead & (0x7f >> length);
    for (size_t i = 1; i < length; ++i) {
        if ((byte(i) & 0xc0) != 0x80)
            return 0;
        cp = cp << 6 | (byte(i) & 0x3f);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
    return length;
}

} // namespace

std::span<const SensorProperty> sensorProperties() {
    return kSensorProperties;
}

const SensorProperty* findSensorProperty(std::string_view name) {
    for (const SensorProperty& p : kSensorProperties)
        if (name == p.name)
            return &p;
    return nullptr;
}

int appendPropertyValue(sd_bus_message* reply, const PropertyValue& value) {
    struct Append {
        sd_bus_message* m;
        int operator()(const std::string& v) const {
            return sd_bus_message_append(m, "s", v.c_str());
        }
        int operator()(double v) const { return sd_bus_message_append(m, "d", v); }
        int operator()(bool v) const { return sd_bus_message_append(m, "b", int(v)); }
        int operator()(uint32_t v) const { return sd_bus_message_append(m, "u", v); }
        int operator()(uint64_t v) const { return sd_bus_message_append(m, "t", v); }
        int operator()(std::span<const double> v) const {
            return sd_bus_message_append_array(m, 'd', v.data(), v.size_bytes());
        }
    };
    return std::visit(Append{reply}, value);
}

std::vector<const char*> changedSensorProperties(const SensorState& before,
                                                 const SensorState& after) {
    std::vector<const char*> changed;
    for (const SensorProperty& p : kSensorProperties)
        if (!sameValue(p.read(before), p.read(after)))
            changed.push_back(p.name);
    return changed;
}

std::string busSafeText(std::string_view text) {
    const std::string escaped = escapeControl(text);
    std::string out;
    out.reserve(escaped.size());
    for (std::string_view rest = escaped; !rest.empty();) {
        const size_t n = utf8Length(rest);
        if (n == 0) {
            out += "\xef\xbf\xbd"; // U+FFFD REPLACEMENT CHARACTER
            rest.remove_prefix(1);
        } else {
            out.append(rest.substr(0, n));
            rest.remove_prefix(n);
        }
    }
    return out;
}

} // namespace accel
