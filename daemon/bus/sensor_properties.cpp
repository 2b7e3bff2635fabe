// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/sensor_properties.h"

namespace accel {

namespace {

PropertyValue text(const std::string& s) {
    return busSafeText(s);
}

// An "ad" property: the array as it is held (a matrix row-major, a vector x y z).
PropertyValue doubles(std::span<const double> values) {
    return PropertyValue(values);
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
    {"Matrix", "ad", [](const SensorState& s) { return doubles(s.calibration.matrix); }},
    {"Offset", "ad", [](const SensorState& s) { return doubles(s.calibration.offset); }},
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
    {"GyroScale", "ad", [](const SensorState& s) { return doubles(s.calibration.gyroScale); }},
    {"GyroMisalignment", "ad",
     [](const SensorState& s) { return doubles(s.calibration.gyroMisalignment); }},
    {"GyroBias", "ad", [](const SensorState& s) { return doubles(s.gyroBias.bias); }},
    {"GyroBiasSource", "s", [](const SensorState& s) { return text(s.gyroBias.source); }},
    {"GyroBiasEstimate", "ad", [](const SensorState& s) { return doubles(s.gyroBias.estimate); }},
    {"GyroBiasEstimateRests", "u",
     [](const SensorState& s) { return PropertyValue(s.gyroBias.estimateRests); }},
    {"GyroThermalCompensation", "b",
     [](const SensorState& s) { return PropertyValue(s.gyroBias.thermal); }},
};

} // namespace

std::span<const SensorProperty> sensorProperties() {
    return kSensorProperties;
}

const SensorProperty* findSensorProperty(std::string_view name) {
    return findProperty(sensorProperties(), name);
}

std::vector<const char*> changedSensorProperties(const SensorState& before,
                                                 const SensorState& after) {
    return changedProperties(sensorProperties(), before, after);
}

} // namespace accel
