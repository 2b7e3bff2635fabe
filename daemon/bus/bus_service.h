// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <memory>
#include <string>

#include <systemd/sd-bus.h>
#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/calibrator_controller.h"
#include "bus/polkit.h"
#include "bus/sensor_object.h"
#include "bus/wizard_object.h"
#include "session/calibration_session.h"

namespace accel {

/*
 * The daemon's D-Bus face: one connection attached to the daemon's sd-event
 * loop, the name io.accelcal.Calibrator1 and the object
 * /io/accelcal/Calibrator1 with its Sensor and Wizard interfaces.
 */
class BusService {
public:
    /*
     * `bus` is "system", "session" or a D-Bus address ("unix:path=...").
     * Returns once the name is owned, so the caller may report readiness.
     */
    static Result<std::unique_ptr<BusService>> create(sd_event* event, const std::string& bus,
                                                      CalibratorController& controller,
                                                      CalibrationSession& session);
    ~BusService();
    BusService(const BusService&) = delete;
    BusService& operator=(const BusService&) = delete;

    SensorObject& sensor() { return *sensor_; }
    sd_bus* bus() const { return bus_.get(); }

private:
    BusService() = default;

    SdBusPtr bus_;
    std::unique_ptr<PolkitAuthorizer> authorizer_;
    std::unique_ptr<SensorObject> sensor_;
    std::unique_ptr<WizardObject> wizard_;
};

// Connects to "system", "session" or an address, without attaching it.
Result<SdBusPtr> connectBus(const std::string& bus);

} // namespace accel
