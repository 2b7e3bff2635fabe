// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <memory>

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/calibrator_controller.h"
#include "bus/polkit.h"

namespace accel {

/*
 * io.accelcal.Calibrator1.Sensor: the device, the calibration in effect and
 * the newest reading.  Properties mirror what the daemon pushes with
 * setStatus()/setCalibration(); changes are announced with
 * PropertiesChanged.  Reset() is authorized like every calibration change.
 */
class SensorObject {
public:
    static Result<std::unique_ptr<SensorObject>>
    create(sd_bus* bus, CalibratorController& controller, PolkitAuthorizer& authorizer);
    ~SensorObject() = default;
    SensorObject(const SensorObject&) = delete;
    SensorObject& operator=(const SensorObject&) = delete;

    void setStatus(const SensorStatus& status);
    void setCalibration(const CalibrationStatus& calibration);
    void setDrift(const DriftStatus& drift);
    // The RecalibrationAdvised(s reason) signal.
    void adviseRecalibration(const std::string& reason);

    const SensorStatus& status() const { return status_; }
    const CalibrationStatus& calibration() const { return calibration_; }
    const DriftStatus& drift() const { return drift_; }

private:
    SensorObject(sd_bus* bus, CalibratorController& controller, PolkitAuthorizer& authorizer);

    static const sd_bus_vtable kVtable[];
    static int getProperty(sd_bus* bus, const char* path, const char* interface,
                           const char* property, sd_bus_message* reply, void* userdata,
                           sd_bus_error* error) noexcept;

    int appendProperty(const char* property, sd_bus_message* reply, sd_bus_error* error) const;
    int getReading(sd_bus_message* call, sd_bus_error* error);
    int reset(sd_bus_message* call, sd_bus_error* error);

    sd_bus* bus_;
    CalibratorController& controller_;
    PolkitAuthorizer& authorizer_;
    SdBusSlotPtr slot_;
    SensorStatus status_;
    CalibrationStatus calibration_;
    DriftStatus drift_;
};

} // namespace accel
