// SPDX-License-Identifier: LGPL-2.1-or-later
#include "session/calibration_session.h"

#include <fmt/core.h>

#include "base/log.h"
#include "capture/calibrate.h"
#include "capture/capture.h"
#include "session/calibration_record.h"
#include "session/gyro_bias.h"
#include "session/gyro_scale.h"

namespace accel {

namespace {

std::string rejectionText(const CalibrationFailure& failure) {
    std::string text = failure.reason;
    for (const PoseRejection& r : failure.rejections)
        text += fmt::format("; pose {} ({}): {}", r.pose, r.label, r.reason);
    return text;
}

// The design a session would use when Start gives no pose count.
constexpr unsigned kDefaultPoses = StartRequest{}.poses;

} // namespace

CalibrationSession::CalibrationSession(CalibrationCommitter& committer,
                                       const SessionDefaults& defaults)
    : committer_(committer), defaults_(defaults), wizard_(this) {
}

CalibrationSession::~CalibrationSession() = default;

void CalibrationSession::changed() {
    if (listener_)
        listener_->sessionChanged();
    if (activityListener_)
        activityListener_();
}

void CalibrationSession::end() {
    owner_.clear();
    changed();
}

void CalibrationSession::setDevice(const std::optional<SessionDevice>& device) {
    if (device) {
        if (lastScale_ && *lastScale_ != device->scale)
            abandon("the sensor's full-scale setting changed");
        lastScale_ = device->scale;
    }
    device_ = device;
}

void CalibrationSession::feed(std::span<const Sample> samples) {
    if (wizard_.state() == WizardState::Idle)
        return;
    wizard_.feed(samples);
    changed();
}

Result<void> CalibrationSession::checkStart(const std::string& caller) const {
    if (saving_)
        return fail(ErrorKind::Busy,
                    fmt::format("Failed to start: the calibration asked for by {} is being saved",
                                saving_->caller));
    if (!owner_.empty() && owner_ != caller)
        return fail(ErrorKind::Busy,
                    fmt::format("A calibration is already in progress, owned by {}", owner_));
    return {};
}

Result<void> CalibrationSession::start(const std::string& caller, const StartRequest& request) {
    // Checked again here: the caller may have waited for polkit meanwhile.
    if (Result<void> allowed = checkStart(caller); !allowed)
        return allowed;
    if (caller.empty())
        return fail(ErrorKind::InvalidArgs, "Failed to start: the caller has no name");
    if (!device_ || !(device_->scale > 0))
        return fail(ErrorKind::NoDevice, "Failed to start: the sensor is not streaming");

    const WizardOptions options = resolveStartRequest(request, defaults_, *device_);
    if (wizard_.state() != WizardState::Idle)
        wizard_.cancel();
    Result<void> started = wizard_.start(options);
    if (!started) {
        end();
        return started;
    }
    owner_ = caller;
    ++generation_;
    log::info("Calibration started by {}: {} poses, {} s per pose, auto capture {}", owner_,
              options.poses, options.secondsPerPose, options.autoCapture ? "on" : "off");
    changed();
    return {};
}

Result<void> CalibrationSession::checkCalibrationChange(const std::string& caller,
                                                        std::string_view what) const {
    if (saving_)
        return fail(ErrorKind::Busy,
                    fmt::format("Failed to {}: the calibration asked for by {} is being saved",
                                what, saving_->caller));
    if (!owner_.empty() && owner_ != caller)
        return fail(
            ErrorKind::Busy,
            fmt::format("Failed to {}: a calibration is in progress, owned by {}", what, owner_));
    return {};
}

Result<void> CalibrationSession::checkOwner(const std::string& caller) const {
    if (owner_.empty())
        return fail(ErrorKind::InvalidState, "No calibration is in progress: call Start first");
    if (owner_ != caller)
        return fail(ErrorKind::Busy,
                    fmt::format("The calibration in progress belongs to {}", owner_));
    return {};
}

Result<void> CalibrationSession::capture(const std::string& caller, unsigned pose) {
    if (Result<void> owned = checkOwner(caller); !owned)
        return owned;
    Result<void> captured = wizard_.capture(pose);
    changed();
    return captured;
}

Result<void> CalibrationSession::extend(const std::string& caller, unsigned poses) {
    if (Result<void> owned = checkOwner(caller); !owned)
        return owned;
    if (saving_)
        return fail(ErrorKind::Busy, "Failed to extend: the result is being saved");
    Result<void> extended = wizard_.extend(poses);
    changed();
    return extended;
}

Result<std::string> CalibrationSession::fit(const std::string& caller) {
    if (Result<void> owned = checkOwner(caller); !owned)
        return std::unexpected(owned.error());
    if (saving_)
        return fail(ErrorKind::Busy, "Failed to fit: the result is being saved");
    if (wizard_.state() != WizardState::Review)
        return fail(ErrorKind::InvalidState,
                    fmt::format("Failed to fit: {} of {} poses captured", wizard_.capturedCount(),
                                wizard_.poseCount()));
    // Nine to eighteen pose means and their leave-one-out refits: a few
    // milliseconds, well within a method call.  The wizard's Finished waits
    // for the gyro's verdict, which it then carries too.
    heldFinished_.emplace();
    auto outcome = wizard_.fit();
    std::optional<std::pair<bool, std::string>> finish = std::move(*heldFinished_);
    heldFinished_.reset();
    fittedGyro_.reset();
    if (!outcome) {
        if (finish && listener_)
            listener_->finished(finish->first, finish->second);
        changed();
        return fail(ErrorKind::Rejected, "Calibration rejected: " + rejectionText(outcome.error()));
    }
    nlohmann::json report = reportToJson(*outcome);
    if (std::optional<GyroCalibration> gyro = gyroBiasOf(wizard_, device_)) {
        // The moves between the poses, integrated some 19 times an
        // iteration for each of nine fits: at most 200 readings a second
        // of them (wizard/gyro_moves.h), tens of milliseconds in all.
        const GyroScaleOutcome scale =
            fitGyroScaleOfRun(wizard_, *outcome, device_->gyroScale, gyro->bias);
        gyro->axes = scale.axes();
        report["gyro"] = gyroRunToJson(*gyro, scale);
        log::info("Gyro scale and misalignment from {} moves between the poses: {}", scale.moves,
                  scale.verdict.text);
        if (finish)
            finish->second += "; the gyro's scale and misalignment: " + scale.verdict.text;
        fittedGyro_ = std::move(gyro);
    }
    if (finish && listener_)
        listener_->finished(finish->first, finish->second);
    changed();
    return report.dump();
}

Result<void> CalibrationSession::save(const std::string& caller, SaveDone done) {
    if (Result<void> owned = checkOwner(caller); !owned)
        return owned;
    if (saving_)
        return fail(ErrorKind::Busy, "Failed to save: a save is in progress");
    const std::optional<CalibrationReport>& report = wizard_.report();
    if (wizard_.state() != WizardState::Review || !report)
        return fail(ErrorKind::InvalidState,
                    "Failed to save: there is no accepted fit (call Fit first)");

    CalibrationRecord record = makeCalibrationRecord(*report, wizard_.options().device,
                                                     currentTimeUs(), newCalibrationId());
    record.gyro = fittedGyro_; // as Fit reported it
    saving_ = Saving{generation_, caller, record.id};
    committer_.commitCalibration(record, [this, done = std::move(done)](Result<void> committed) {
        const Saving finished = *saving_;
        saving_.reset();
        if (!committed) {
            changed();
            done(fail(ErrorKind::StoreFailed, committed.error().message));
            return;
        }
        const bool same = finished.generation == generation_ && owner_ == finished.caller;
        log::notice("Calibration {} saved by {}{}", finished.id, finished.caller,
                    same ? "" : " (its session had already ended)");
        if (same) {
            (void)wizard_.finish();
            end();
        } else {
            changed();
        }
        done({});
    });
    return {};
}

Result<void> CalibrationSession::cancel(const std::string& caller) {
    if (Result<void> owned = checkOwner(caller); !owned)
        return owned;
    if (saving_)
        return fail(ErrorKind::Busy, "Failed to cancel: the result is being saved");
    log::info("Calibration cancelled by {}", owner_);
    wizard_.cancel();
    end();
    return {};
}

Result<std::string> CalibrationSession::exportCapture(const std::string& caller) const {
    if (Result<void> owned = checkOwner(caller); !owned)
        return std::unexpected(owned.error());
    if (wizard_.capturedCount() == 0)
        return fail(ErrorKind::InvalidState, "Failed to export: no pose has been captured yet");
    return formatCaptureJson(wizard_.exportCapture());
}

Result<PoseSpec> CalibrationSession::describePose(unsigned pose) const {
    std::optional<PoseSpec> spec = wizard_.describePose(pose);
    if (!spec && wizard_.state() == WizardState::Idle) {
        std::vector<PoseSpec> design = poseDesign(kDefaultPoses);
        if (pose >= 1 && pose <= design.size())
            spec = design[pose - 1];
    }
    if (!spec)
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("No pose {} in a design of {} poses", pose,
                                wizard_.poseCount() ? wizard_.poseCount() : kDefaultPoses));
    return *spec;
}

void CalibrationSession::abandon(const std::string& reason) {
    if (wizard_.state() == WizardState::Idle && owner_.empty())
        return;
    log::warning("Cancelling the calibration of {}: {}", owner_, reason);
    wizard_.cancel();
    end();
}

void CalibrationSession::callerLeft(const std::string& caller) {
    if (!caller.empty() && caller == owner_)
        abandon(fmt::format("its owner {} left the bus", caller));
}

// CalibrationWizard::Listener

void CalibrationSession::poseCaptured(unsigned pose) {
    log::info("Pose {} captured", pose);
    if (listener_)
        listener_->poseCaptured(pose);
}

void CalibrationSession::poseRejected(unsigned pose, const std::string& reason) {
    log::info("Pose {} rejected: {}", pose, reason);
    if (listener_)
        listener_->poseRejected(pose, reason);
}

void CalibrationSession::progress(double fraction) {
    if (listener_)
        listener_->progress(fraction);
}

void CalibrationSession::finished(bool ok, const std::string& message) {
    if (heldFinished_) {
        *heldFinished_ = std::make_pair(ok, message);
        return;
    }
    if (listener_)
        listener_->finished(ok, message);
}

} // namespace accel
