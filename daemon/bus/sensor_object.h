// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <chrono>
#include <limits>
#include <memory>

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/calibrator_controller.h"
#include "bus/polkit.h"
#include "bus/sensor_properties.h"
#include "session/calibration_session.h"

namespace accel {

/*
 * io.accelcal.Calibrator1.Sensor: the device, the calibration in effect and
 * the newest reading.  Properties mirror what the daemon pushes with
 * setStatus()/setCalibration(); changes are announced with
 * PropertiesChanged.  Reset() and Restore() are authorized like every
 * calibration change, and refused (Busy) while another caller's session
 * runs; ListHistory() is open to everyone, like the properties.
 */
class SensorObject {
public:
    // `session`: Reset and Restore are refused while someone else's runs.
    static Result<std::unique_ptr<SensorObject>> create(sd_bus* bus,
                                                        CalibratorController& controller,
                                                        const CalibrationSession& session,
                                                        PolkitAuthorizer& authorizer);
    ~SensorObject() = default;
    SensorObject(const SensorObject&) = delete;
    SensorObject& operator=(const SensorObject&) = delete;

    void setStatus(const SensorStatus& status);
    void setCalibration(const CalibrationStatus& calibration);
    void setDrift(const DriftStatus& drift);
    void setGyroBias(const GyroBiasStatus& gyroBias);
    // The RecalibrationAdvised(s reason) signal.
    void adviseRecalibration(const std::string& reason);
    /*
     * The newest die temperature (NaN: none), fed with every batch.
     * Temperature shows, and PropertiesChanged announces, the value once it
     * moved by kTemperatureStepC since the last announcement, at most once
     * per kTemperatureInterval; NaN to a number and back at once.  A sensor
     * at 1 kHz so costs a comparison per batch, not a signal per sample.
     */
    void setTemperature(double celsius);
    double temperature() const { return state_.temperatureC; }

    static constexpr double kTemperatureStepC = 0.1;
    static constexpr std::chrono::milliseconds kTemperatureInterval{1000};

    const SensorStatus& status() const { return state_.status; }
    const CalibrationStatus& calibration() const { return state_.calibration; }
    const DriftStatus& drift() const { return state_.drift; }
    const GyroBiasStatus& gyroBias() const { return state_.gyroBias; }

private:
    SensorObject(sd_bus* bus, CalibratorController& controller, const CalibrationSession& session,
                 PolkitAuthorizer& authorizer);

    // Made once from the property table (bus/sensor_properties.h) and the
    // methods.
    static const sd_bus_vtable* vtable();
    static int getProperty(sd_bus* bus, const char* path, const char* interface,
                           const char* property, sd_bus_message* reply, void* userdata,
                           sd_bus_error* error) noexcept;

    // Moves to `next` and announces what changed.
    void publish(const SensorState& next);
    int getReading(sd_bus_message* call, sd_bus_error* error);
    int reset(sd_bus_message* call, sd_bus_error* error);
    int setThermalDrift(sd_bus_message* call, sd_bus_error* error);
    int setGyroThermalDrift(sd_bus_message* call, sd_bus_error* error);
    // Both: the arguments read and checked, then authorized and stored.
    int setDriftModel(sd_bus_message* call, sd_bus_error* error, ThermalSensor sensor);
    int listHistory(sd_bus_message* call, sd_bus_error* error);
    int driftHistory(sd_bus_message* call, sd_bus_error* error);
    int restore(sd_bus_message* call, sd_bus_error* error);

    sd_bus* bus_;
    CalibratorController& controller_;
    const CalibrationSession& session_;
    PolkitAuthorizer& authorizer_;
    SdBusSlotPtr slot_;
    SensorState state_;
    std::chrono::steady_clock::time_point temperatureAnnounced_{};
};

} // namespace accel
