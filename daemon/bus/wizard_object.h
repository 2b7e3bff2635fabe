// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "bus/calibrator_controller.h"
#include "bus/polkit.h"
#include "bus/sd_ptr.h"
#include "bus/sensor_object.h"
#include "sensor/sample.h"
#include "wizard/calibration_wizard.h"

namespace accel {

// Where Start() takes g from when its options do not say (the daemon's config).
struct WizardDefaults {
    std::optional<double> gravity;
    std::optional<double> latitude;
    std::optional<double> altitude;
};

/*
 * io.accelcal.Calibrator1.Wizard: thin D-Bus handlers around the pure
 * CalibrationWizard.  One session at a time, owned by the peer that called
 * Start(); others get Error.Busy, and the session is cancelled when the
 * owner leaves the bus (sd_bus_track).  The wizard's events become the
 * PoseCaptured, PoseRejected, Progress and Finished signals.
 */
class WizardObject : private CalibrationWizard::Listener {
public:
    static Result<std::unique_ptr<WizardObject>>
    create(sd_bus* bus, CalibratorController& controller, PolkitAuthorizer& authorizer,
           const SensorObject& sensor, const WizardDefaults& defaults);
    ~WizardObject() override;
    WizardObject(const WizardObject&) = delete;
    WizardObject& operator=(const WizardObject&) = delete;

    // Live samples, in time order; ignored while no session runs.
    void feed(std::span<const Sample> samples);

    // New defaults (a configuration reload); a running session keeps its own.
    void setDefaults(const WizardDefaults& defaults) { defaults_ = defaults; }

    // The device went away or changed scale: a session cannot continue.
    void abandon(const std::string& reason);

    const CalibrationWizard& wizard() const { return wizard_; }
    const std::string& owner() const { return owner_; }

private:
    WizardObject(sd_bus* bus, CalibratorController& controller, PolkitAuthorizer& authorizer,
                 const SensorObject& sensor, const WizardDefaults& defaults);

    static const sd_bus_vtable kVtable[];
    static int getProperty(sd_bus* bus, const char* path, const char* interface,
                           const char* property, sd_bus_message* reply, void* userdata,
                           sd_bus_error* error) noexcept;
    static int onOwnerGone(sd_bus_track* track, void* userdata) noexcept;

    int appendProperty(const char* property, sd_bus_message* reply, sd_bus_error* error) const;
    int start(sd_bus_message* call, sd_bus_error* error);
    int startAuthorized(sd_bus_message* call, sd_bus_error* error, const WizardOptions& options);
    int capture(sd_bus_message* call, sd_bus_error* error);
    int fit(sd_bus_message* call, sd_bus_error* error);
    int save(sd_bus_message* call, sd_bus_error* error);
    int saveAuthorized(sd_bus_message* call, sd_bus_error* error);
    int cancel(sd_bus_message* call, sd_bus_error* error);
    int exportCapture(sd_bus_message* call, sd_bus_error* error);
    int describePose(sd_bus_message* call, sd_bus_error* error);

    // Error.Busy / InvalidState unless the caller owns the session.
    int checkOwner(sd_bus_message* call, sd_bus_error* error) const;
    Result<void> takeOwnership(sd_bus_message* call);
    void releaseOwnership();
    // Emits changes of State, Pose, PoseCount, Progress, Owner, LastError.
    void syncProperties();

    // CalibrationWizard::Listener
    void poseCaptured(unsigned pose) override;
    void poseRejected(unsigned pose, const std::string& reason) override;
    void progress(double fraction) override;
    void finished(bool ok, const std::string& message) override;

    sd_bus* bus_;
    CalibratorController& controller_;
    PolkitAuthorizer& authorizer_;
    const SensorObject& sensor_;
    WizardDefaults defaults_;
    CalibrationWizard wizard_;
    SdBusSlotPtr slot_;
    SdBusTrackPtr track_;
    std::string owner_;
    double signalledProgress_ = 0; // the last Progress signal's fraction
    bool saving_ = false;          // a Save's write is in progress

    // What the last PropertiesChanged said, to emit only real changes.
    struct Shown {
        WizardState state = WizardState::Idle;
        unsigned pose = 0, poseCount = 0;
        double progress = 0;
        std::string owner, lastError;
    } shown_;
};

} // namespace accel
