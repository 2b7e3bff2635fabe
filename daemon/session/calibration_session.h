// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "base/result.h"
#include "capture/pose_design.h"
#include "sensor/sample.h"
#include "session/calibration_committer.h"
#include "session/start_request.h"
#include "store/gyro_calibration.h"
#include "wizard/calibration_wizard.h"

namespace accel {

/*
 * One calibration session at a time: the wizard, the samples it is fed, its
 * owner, and the save of its result.  Pure domain code: callers are named by
 * an opaque string (the D-Bus layer uses the caller's unique bus name), and
 * the store is reached through a CalibrationCommitter.
 *
 * Rules, each with the error kind it gives:
 *  - a session belongs to the caller that started it; others get Busy, and
 *    a call on no session gets InvalidState;
 *  - while a Save is being written, Start, Fit and Cancel get Busy;
 *  - a Save's completion finishes only the session it was asked for (if the
 *    owner left meanwhile, it only clears the save) and the log names the
 *    caller who asked for the Save;
 *  - Start needs a streaming device (NoDevice); a change of the device's
 *    scale abandons the session.
 */
class CalibrationSession : private CalibrationWizard::Listener {
public:
    // The session's events, for the D-Bus layer's signals and properties.
    class Listener {
    public:
        virtual ~Listener() = default;
        // State, pose, progress, owner or last error may have changed.
        virtual void sessionChanged() {}
        virtual void poseCaptured(unsigned /*pose*/) {}
        virtual void poseRejected(unsigned /*pose*/, const std::string& /*reason*/) {}
        virtual void progress(double /*fraction*/) {}
        virtual void finished(bool /*ok*/, const std::string& /*message*/) {}
    };

    CalibrationSession(CalibrationCommitter& committer, const SessionDefaults& defaults);
    ~CalibrationSession() override;
    CalibrationSession(const CalibrationSession&) = delete;
    CalibrationSession& operator=(const CalibrationSession&) = delete;

    void setListener(Listener* listener) { listener_ = listener; }
    // Told whenever active() may have changed: the daemon keeps the sensor
    // on while a session runs or saves.
    void setActivityListener(std::function<void()> listener) {
        activityListener_ = std::move(listener);
    }
    bool active() const { return !owner_.empty() || saving_.has_value(); }

    // New defaults (a configuration reload); a running session keeps its own.
    void setDefaults(const SessionDefaults& defaults) { defaults_ = defaults; }

    // The streaming device, or nullopt while there is none.  A new scale
    // abandons a running session (its captures are in the old counts).
    void setDevice(const std::optional<SessionDevice>& device);

    // Live samples, in time order; ignored while no session runs.
    void feed(std::span<const Sample> samples);

    // Busy unless `caller` may start now (no session, or its own; no save).
    Result<void> checkStart(const std::string& caller) const;
    // Starts afresh (the owner restarting begins again whatever the state).
    Result<void> start(const std::string& caller, const StartRequest& request);

    // Busy while someone else's session runs or a save is written: `caller`
    // may not change the calibration under it (Reset, Restore); `what`
    // names the change in the message ("reset").
    Result<void> checkCalibrationChange(const std::string& caller, std::string_view what) const;

    // InvalidState without a session, Busy when it is someone else's.
    Result<void> checkOwner(const std::string& caller) const;
    Result<void> capture(const std::string& caller, unsigned pose);
    // More poses for a session in review (CalibrationWizard::extend).
    Result<void> extend(const std::string& caller, unsigned poses);
    /*
     * Fits the captured poses and returns the report, the JSON document that
     * `calib-wizard fit --json` prints (capture/report_json.cpp): the one
     * form in which the fit's figures leave the session.  Rejected names
     * each refused pose.
     */
    Result<std::string> fit(const std::string& caller);

    /*
     * Stores the accepted fit.  Errors known at once are returned and `done`
     * is not called; otherwise `done` runs once the write completed.  On a
     * store failure the session stays in review, to retry or export.
     */
    using SaveDone = std::function<void(Result<void>)>;
    Result<void> save(const std::string& caller, SaveDone done);

    Result<void> cancel(const std::string& caller);
    // The poses captured so far as an accelcal-capture/1 document
    // (InvalidState before the first).
    Result<std::string> exportCapture(const std::string& caller) const;

    // A pose of the session's design, or of the default design when idle.
    Result<PoseSpec> describePose(unsigned pose) const;

    // Ends the session without a result (its owner left, the device changed).
    void abandon(const std::string& reason);
    // `caller` left: abandons the session if it was theirs.
    void callerLeft(const std::string& caller);

    const CalibrationWizard& wizard() const { return wizard_; }
    const std::string& owner() const { return owner_; }
    bool saving() const { return saving_.has_value(); }

private:
    // CalibrationWizard::Listener
    void poseCaptured(unsigned pose) override;
    void poseRejected(unsigned pose, const std::string& reason) override;
    void progress(double fraction) override;
    void finished(bool ok, const std::string& message) override;

    void end();
    void changed();

    struct Saving {
        uint64_t generation = 0; // the session the save was asked for
        std::string caller;
        std::string id;
    };

    CalibrationCommitter& committer_;
    SessionDefaults defaults_;
    std::optional<SessionDevice> device_;
    std::optional<double> lastScale_; // of the last device seen, across losses
    CalibrationWizard wizard_;
    Listener* listener_ = nullptr;
    std::function<void()> activityListener_;
    std::string owner_;
    uint64_t generation_ = 0; // counts sessions, so a late completion knows its own
    std::optional<Saving> saving_;
    // The gyro's bias (and T and K, when they apply) as the last Fit gave
    // them: what Save stores.
    std::optional<GyroCalibration> fittedGyro_;
    // Set during Fit: the wizard's finished() is held here, to be sent with
    // the gyro's verdict added.
    std::optional<std::optional<std::pair<bool, std::string>>> heldFinished_;
};

} // namespace accel
