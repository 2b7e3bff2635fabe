// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/polkit.h"
#include "bus/wizard_properties.h"
#include "session/calibration_session.h"

namespace accel {

/*
 * io.accelcal.Calibrator1.Wizard: the D-Bus face of the CalibrationSession.
 * It translates calls into session calls (the caller named by its unique
 * bus name), session errors into named D-Bus errors, the session's events
 * into the PoseCaptured, PoseRejected, Progress and Finished signals and
 * PropertiesChanged, and tracks the owner on the bus (sd_bus_track), so
 * that the session ends when its owner leaves.
 */
class WizardObject : private CalibrationSession::Listener {
public:
    static Result<std::unique_ptr<WizardObject>> create(sd_bus* bus, CalibrationSession& session,
                                                        PolkitAuthorizer& authorizer);
    ~WizardObject() override;
    WizardObject(const WizardObject&) = delete;
    WizardObject& operator=(const WizardObject&) = delete;

private:
    WizardObject(sd_bus* bus, CalibrationSession& session, PolkitAuthorizer& authorizer);

    static const sd_bus_vtable* vtable();
    static int getProperty(sd_bus* bus, const char* path, const char* interface,
                           const char* property, sd_bus_message* reply, void* userdata,
                           sd_bus_error* error) noexcept;
    static int onOwnerGone(sd_bus_track* track, void* userdata) noexcept;

    // What the properties show now.
    WizardView current() const;
    int start(sd_bus_message* call, sd_bus_error* error);
    int startAuthorized(sd_bus_message* call, sd_bus_error* error, const StartRequest& request);
    int capture(sd_bus_message* call, sd_bus_error* error);
    int extend(sd_bus_message* call, sd_bus_error* error);
    int fit(sd_bus_message* call, sd_bus_error* error);
    int save(sd_bus_message* call, sd_bus_error* error);
    int saveAuthorized(sd_bus_message* call, sd_bus_error* error);
    int cancel(sd_bus_message* call, sd_bus_error* error);
    int exportCapture(sd_bus_message* call, sd_bus_error* error);
    int describePose(sd_bus_message* call, sd_bus_error* error);

    // Watches the session's owner on the bus, from its Start on.
    Result<void> trackOwner(sd_bus_message* call);

    // CalibrationSession::Listener
    void sessionChanged() override;
    void poseCaptured(unsigned pose) override;
    void poseRejected(unsigned pose, const std::string& reason) override;
    void progress(double fraction) override;
    void finished(bool ok, const std::string& message) override;

    sd_bus* bus_;
    CalibrationSession& session_;
    PolkitAuthorizer& authorizer_;
    SdBusSlotPtr slot_;
    SdBusTrackPtr track_;
    std::string tracked_;          // the name track_ watches
    double signalledProgress_ = 0; // the last Progress signal's fraction

    // What the last PropertiesChanged said, to emit only real changes.
    WizardView shown_;
};

} // namespace accel
