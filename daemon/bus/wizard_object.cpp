// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/wizard_object.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string_view>

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include "api.h"
#include "base/log.h"
#include "base/unique_fd.h"
#include "bus/bus_error.h"
#include "bus/bus_message.h"
#include "bus/emit.h"
#include "bus/start_options.h"
#include "capture/capture.h"
#include "store/calibration_store.h"

namespace accel {

namespace {

// Progress is emitted in steps of this much, not once per sample.
constexpr double kProgressStep = 0.02;

/*
 * ExportCapture writes where the caller asks, with the daemon's rights: so
 * only a new file (never over an existing one, never through a symlink), at
 * an absolute path.
 */
Result<void> writeNewFile(const std::string& path, std::string_view contents) {
    if (path.empty() || path[0] != '/')
        return fail(-EINVAL,
                    fmt::format("Failed to export to '{}': the path must be absolute", path));
    UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644));
    if (!fd)
        return fail(-errno, fmt::format("Failed to create {}: {}", path, strerror(errno)));
    size_t done = 0;
    while (done < contents.size()) {
        ssize_t n = ::write(fd.get(), contents.data() + done, contents.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            int e = errno;
            ::unlink(path.c_str());
            return fail(-e, fmt::format("Failed to write {}: {}", path, strerror(e)));
        }
        done += size_t(n);
    }
    if (::fsync(fd.get()) < 0) {
        int e = errno;
        ::unlink(path.c_str());
        return fail(-e, fmt::format("Failed to write {}: {}", path, strerror(e)));
    }
    return {};
}

int wizardError(sd_bus_error* error, const Error& cause) {
    const char* name = api::kErrorInvalidState;
    if (cause.code == -EINVAL)
        name = api::kErrorInvalidArgs;
    else if (cause.code == -EALREADY)
        name = api::kErrorRejected;
    return setBusError(error, name, cause.message);
}

std::string rejectionText(const CalibrationFailure& failure) {
    std::string text = failure.reason;
    for (const PoseRejection& r : failure.rejections)
        text += fmt::format("; pose {} ({}): {}", r.pose, r.label, r.reason);
    return text;
}

} // namespace

#define ACCEL_WIZARD_PROPERTY(name, signature)                                                     \
    SD_BUS_PROPERTY(name, signature, &WizardObject::getProperty, 0,                                \
                    SD_BUS_VTABLE_PROPERTY_EMITS_CHANGE)

const sd_bus_vtable WizardObject::kVtable[] = {
    SD_BUS_VTABLE_START(0),
    ACCEL_WIZARD_PROPERTY("State", "s"),
    ACCEL_WIZARD_PROPERTY("Pose", "u"),
    ACCEL_WIZARD_PROPERTY("PoseCount", "u"),
    ACCEL_WIZARD_PROPERTY("Progress", "d"),
    ACCEL_WIZARD_PROPERTY("Owner", "s"),
    ACCEL_WIZARD_PROPERTY("LastError", "s"),
    SD_BUS_METHOD_WITH_ARGS("Start", SD_BUS_ARGS("a{sv}", options), SD_BUS_NO_RESULT,
                            (&methodTrampoline<WizardObject, &WizardObject::start>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("Capture", SD_BUS_ARGS("u", pose), SD_BUS_NO_RESULT,
                            (&methodTrampoline<WizardObject, &WizardObject::capture>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("Fit", SD_BUS_NO_ARGS, SD_BUS_RESULT("a{sv}", result),
                            (&methodTrampoline<WizardObject, &WizardObject::fit>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("Save", SD_BUS_NO_ARGS, SD_BUS_NO_RESULT,
                            (&methodTrampoline<WizardObject, &WizardObject::save>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("Cancel", SD_BUS_NO_ARGS, SD_BUS_NO_RESULT,
                            (&methodTrampoline<WizardObject, &WizardObject::cancel>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("ExportCapture", SD_BUS_ARGS("s", path), SD_BUS_NO_RESULT,
                            (&methodTrampoline<WizardObject, &WizardObject::exportCapture>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_METHOD_WITH_ARGS("DescribePose", SD_BUS_ARGS("u", pose),
                            SD_BUS_RESULT("s", label, "s", instruction, "ad", direction),
                            (&methodTrampoline<WizardObject, &WizardObject::describePose>),
                            SD_BUS_VTABLE_UNPRIVILEGED),
    SD_BUS_SIGNAL_WITH_ARGS("PoseCaptured", SD_BUS_ARGS("u", pose), 0),
    SD_BUS_SIGNAL_WITH_ARGS("PoseRejected", SD_BUS_ARGS("u", pose, "s", reason), 0),
    SD_BUS_SIGNAL_WITH_ARGS("Progress", SD_BUS_ARGS("d", fraction), 0),
    SD_BUS_SIGNAL_WITH_ARGS("Finished", SD_BUS_ARGS("b", ok, "s", message), 0),
    SD_BUS_VTABLE_END,
};

#undef ACCEL_WIZARD_PROPERTY

WizardObject::WizardObject(sd_bus* bus, CalibratorController& controller,
                           PolkitAuthorizer& authorizer, const SensorObject& sensor,
                           const WizardDefaults& defaults)
    : bus_(bus), controller_(controller), authorizer_(authorizer), sensor_(sensor),
      defaults_(defaults), wizard_(this) {
}

WizardObject::~WizardObject() = default;

Result<std::unique_ptr<WizardObject>>
WizardObject::create(sd_bus* bus, CalibratorController& controller, PolkitAuthorizer& authorizer,
                     const SensorObject& sensor, const WizardDefaults& defaults) {
    std::unique_ptr<WizardObject> object(
        new WizardObject(bus, controller, authorizer, sensor, defaults));
    sd_bus_slot* slot = nullptr;
    int r = sd_bus_add_object_vtable(bus, &slot, api::kObjectPath, api::kWizardInterface, kVtable,
                                     object.get());
    if (r < 0)
        return fail(r, std::string("Failed to register the Wizard interface: ") + strerror(-r));
    object->slot_.reset(slot);
    return object;
}

void WizardObject::feed(std::span<const Sample> samples) {
    if (wizard_.state() == WizardState::Idle)
        return;
    wizard_.feed(samples);
    syncProperties();
}

void WizardObject::abandon(const std::string& reason) {
    if (wizard_.state() == WizardState::Idle)
        return;
    log::warning("Cancelling the calibration of {}: {}", owner_, reason);
    wizard_.cancel();
    releaseOwnership();
    syncProperties();
}

// Properties

int WizardObject::getProperty(sd_bus*, const char*, const char*, const char* property,
                              sd_bus_message* reply, void* userdata, sd_bus_error* error) noexcept {
    auto* self = static_cast<WizardObject*>(userdata);
    return guardCallback("Wizard property",
                         [&] { return self->appendProperty(property, reply, error); });
}

int WizardObject::appendProperty(const char* property, sd_bus_message* reply,
                                 sd_bus_error* error) const {
    const std::string_view name(property);
    if (name == "State")
        return sd_bus_message_append(reply, "s", wizardStateName(wizard_.state()));
    if (name == "Pose")
        return sd_bus_message_append(reply, "u", wizard_.pose());
    if (name == "PoseCount")
        return sd_bus_message_append(reply, "u", wizard_.poseCount());
    if (name == "Progress")
        return sd_bus_message_append(reply, "d", wizard_.progress());
    if (name == "Owner")
        return sd_bus_message_append(reply, "s", owner_.c_str());
    if (name == "LastError")
        return sd_bus_message_append(reply, "s", wizard_.lastError().c_str());
    return sd_bus_error_setf(error, SD_BUS_ERROR_UNKNOWN_PROPERTY, "Unknown property %s", property);
}

void WizardObject::syncProperties() {
    std::vector<const char*> changed;
    Shown now{wizard_.state(),    wizard_.pose(), wizard_.poseCount(),
              wizard_.progress(), owner_,         wizard_.lastError()};
    if (now.state != shown_.state)
        changed.push_back("State");
    if (now.pose != shown_.pose)
        changed.push_back("Pose");
    if (now.poseCount != shown_.poseCount)
        changed.push_back("PoseCount");
    // Progress moves with every sample while capturing; announce steps.
    if (std::abs(now.progress - shown_.progress) >= kProgressStep ||
        (now.progress != shown_.progress && (now.progress == 0 || now.progress == 1)))
        changed.push_back("Progress");
    else
        now.progress = shown_.progress;
    if (now.owner != shown_.owner)
        changed.push_back("Owner");
    if (now.lastError != shown_.lastError)
        changed.push_back("LastError");
    shown_ = now;
    emitPropertiesChanged(bus_, api::kWizardInterface, changed);
}

// Ownership

int WizardObject::checkOwner(sd_bus_message* call, sd_bus_error* error) const {
    if (owner_.empty())
        return setBusError(error, api::kErrorInvalidState,
                           "No calibration is in progress: call Start first");
    const char* sender = sd_bus_message_get_sender(call);
    if (!sender || owner_ != sender)
        return setBusError(error, api::kErrorBusy,
                           fmt::format("The calibration in progress belongs to {}", owner_));
    return 0;
}

Result<void> WizardObject::takeOwnership(sd_bus_message* call) {
    const char* sender = sd_bus_message_get_sender(call);
    if (!sender)
        return fail(-EINVAL, "Failed to start: the caller has no bus name");
    if (owner_ == sender)
        return {};
    releaseOwnership();
    sd_bus_track* track = nullptr;
    int r = sd_bus_track_new(bus_, &track, &WizardObject::onOwnerGone, this);
    SdBusTrackPtr owned(track);
    if (r < 0)
        return fail(r, fmt::format("Failed to track the caller: {}", strerror(-r)));
    if ((r = sd_bus_track_add_sender(track, call)) < 0)
        return fail(r, fmt::format("Failed to track the caller: {}", strerror(-r)));
    track_ = std::move(owned);
    owner_ = sender;
    return {};
}

void WizardObject::releaseOwnership() {
    track_.reset();
    owner_.clear();
}

int WizardObject::onOwnerGone(sd_bus_track*, void* userdata) noexcept {
    auto* self = static_cast<WizardObject*>(userdata);
    return guardCallback("owner disconnect", [&] {
        self->abandon(fmt::format("its owner {} left the bus", self->owner_));
        return 0;
    });
}

// Methods

int WizardObject::start(sd_bus_message* call, sd_bus_error* error) {
    // Arguments first, so that a bad call is answered the same for anyone.
    Result<OptionMap> map = readOptionMap(call);
    if (!map)
        return setBusError(error, api::kErrorInvalidArgs, map.error().message);
    Result<StartRequest> request = parseStartOptions(*map);
    if (!request)
        return setBusError(error, api::kErrorInvalidArgs, request.error().message);

    const char* sender = sd_bus_message_get_sender(call);
    if (!owner_.empty() && (!sender || owner_ != sender))
        return setBusError(
            error, api::kErrorBusy,
            fmt::format("A calibration is already in progress, owned by {}", owner_));

    WizardOptions options;
    options.poses = request->poses;
    if (request->secondsPerPose)
        options.secondsPerPose = *request->secondsPerPose;
    if (request->autoCapture)
        options.autoCapture = *request->autoCapture;
    if (request->gravity || request->latitude) {
        options.gravity = request->gravity;
        options.latitudeDeg = request->latitude;
        options.altitudeM = request->altitude;
    } else {
        options.gravity = defaults_.gravity;
        options.latitudeDeg = defaults_.latitude;
        options.altitudeM = defaults_.altitude;
    }

    return authorizer_.authorize(call, error, [this, options](sd_bus_message* m, sd_bus_error* e) {
        return startAuthorized(m, e, options);
    });
}

int WizardObject::startAuthorized(sd_bus_message* call, sd_bus_error* error,
                                  const WizardOptions& requested) {
    // Re-checked: another caller may have started while polkit was asked.
    const char* sender = sd_bus_message_get_sender(call);
    if (!owner_.empty() && (!sender || owner_ != sender))
        return setBusError(
            error, api::kErrorBusy,
            fmt::format("A calibration is already in progress, owned by {}", owner_));
    const SensorStatus& sensor = sensor_.status();
    if (sensor.state != "streaming" || sensor.scale <= 0)
        return setBusError(error, api::kErrorNoDevice,
                           fmt::format("Failed to start: the sensor is {}", sensor.state));

    WizardOptions options = requested;
    options.scale = sensor.scale;
    options.rateHz = sensor.sampleRate;
    options.device = sensor.device;

    // The owner restarting: begin afresh whatever state the session is in.
    if (wizard_.state() != WizardState::Idle)
        wizard_.cancel();
    Result<void> started = wizard_.start(options);
    if (!started) {
        syncProperties();
        return wizardError(error, started.error());
    }
    Result<void> owned = takeOwnership(call);
    if (!owned) {
        wizard_.cancel();
        syncProperties();
        return setBusError(error, owned.error(), api::kErrorInvalidState);
    }
    log::info("Calibration started by {}: {} poses, {} s per pose, auto capture {}", owner_,
              options.poses, options.secondsPerPose, options.autoCapture ? "on" : "off");
    syncProperties();
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::capture(sd_bus_message* call, sd_bus_error* error) {
    uint32_t pose = 0;
    int r = sd_bus_message_read(call, "u", &pose);
    if (r < 0)
        return r;
    if ((r = checkOwner(call, error)) < 0)
        return r;
    Result<void> captured = wizard_.capture(pose);
    syncProperties();
    if (!captured)
        return wizardError(error, captured.error());
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::fit(sd_bus_message* call, sd_bus_error* error) {
    int r = checkOwner(call, error);
    if (r < 0)
        return r;
    if (wizard_.state() != WizardState::Review)
        return setBusError(error, api::kErrorInvalidState,
                           fmt::format("Failed to fit: {} of {} poses captured",
                                       wizard_.capturedCount(), wizard_.poseCount()));
    // Nine to eighteen pose means and their leave-one-out refits: a few
    // milliseconds, well within a method call.
    auto outcome = wizard_.fit();
    syncProperties();
    if (!outcome)
        return setBusError(error, api::kErrorRejected,
                           "Calibration rejected: " + rejectionText(outcome.error()));

    const CalibrationReport& report = *outcome;
    const CalibrationModel& model = report.fit.model;
    std::array<double, 9> S{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            S[size_t(i * 3 + j)] = model.S(i, j);
    const std::array<double, 3> O{model.O.x(), model.O.y(), model.O.z()};

    sd_bus_message* raw = nullptr;
    r = sd_bus_message_new_method_return(call, &raw);
    SdBusMessagePtr reply(raw);
    if (r < 0)
        return r;
    if ((r = sd_bus_message_open_container(raw, 'a', "{sv}")) < 0 ||
        (r = appendDictDoubles(raw, "S", S)) < 0 || (r = appendDictDoubles(raw, "O", O)) < 0 ||
        (r = appendDictDouble(raw, "residual_rms", report.fit.residualRms)) < 0 ||
        (r = appendDictDouble(raw, "conditioning", report.designConditioning)) < 0 ||
        (r = appendDictDouble(raw, "fit_conditioning", report.fit.conditioning)) < 0 ||
        (r = appendDictUint(raw, "iterations", uint32_t(report.fit.iterations))) < 0 ||
        (r = appendDictBool(raw, "converged", report.fit.converged)) < 0 ||
        (r = appendDictDouble(raw, "g", report.gravity)) < 0 ||
        (r = appendDictDouble(raw, "scale", report.scale)) < 0)
        return r;
    if (report.fit.leaveOneOutRms &&
        (r = appendDictDouble(raw, "loo_rms", *report.fit.leaveOneOutRms)) < 0)
        return r;
    if (report.fit.leaveOneOutMax &&
        (r = appendDictDouble(raw, "loo_max", *report.fit.leaveOneOutMax)) < 0)
        return r;
    if (report.fit.leaveOneOutExpectedRms &&
        (r = appendDictDouble(raw, "loo_expected_rms", *report.fit.leaveOneOutExpectedRms)) < 0)
        return r;
    if (report.sixPositionRms &&
        (r = appendDictDouble(raw, "six_position_rms", *report.sixPositionRms)) < 0)
        return r;
    if ((r = appendDictString(raw, "report", reportToJson(report).dump())) < 0 ||
        (r = sd_bus_message_close_container(raw)) < 0)
        return r;
    return sd_bus_send(nullptr, raw, nullptr);
}

int WizardObject::save(sd_bus_message* call, sd_bus_error* error) {
    // Authorization first: whoever may not change the calibration hears
    // exactly that, whatever the session's state.
    return authorizer_.authorize(
        call, error, [this](sd_bus_message* m, sd_bus_error* e) { return saveAuthorized(m, e); });
}

int WizardObject::saveAuthorized(sd_bus_message* call, sd_bus_error* error) {
    // Checked after polkit answered: the session may have gone meanwhile.
    int r = checkOwner(call, error);
    if (r < 0)
        return r;
    const std::optional<CalibrationReport>& report = wizard_.report();
    if (wizard_.state() != WizardState::Review || !report)
        return setBusError(error, api::kErrorInvalidState,
                           "Failed to save: there is no accepted fit (call Fit first)");

    CalibrationRecord record;
    record.model = report->fit.model;
    record.scale = report->scale;
    record.gravity = report->gravity;
    record.device = sensor_.status().device;
    record.method = fmt::format("gauss-newton/{}", report->poses.size());
    record.createdAtUs = currentTimeUs();
    record.id = newCalibrationId();
    record.metrics["residual_rms"] = report->fit.residualRms;
    record.metrics["conditioning"] = report->designConditioning;
    record.metrics["iterations"] = report->fit.iterations;
    if (report->fit.leaveOneOutRms)
        record.metrics["loo_rms"] = *report->fit.leaveOneOutRms;
    if (report->fit.leaveOneOutMax)
        record.metrics["loo_max"] = *report->fit.leaveOneOutMax;
    if (report->fit.leaveOneOutExpectedRms)
        record.metrics["loo_expected_rms"] = *report->fit.leaveOneOutExpectedRms;
    if (report->sixPositionRms)
        record.metrics["six_position_rms"] = *report->sixPositionRms;

    if (saving_)
        return setBusError(error, api::kErrorBusy, "Failed to save: a save is in progress");
    saving_ = true;
    // The write runs off the loop; the reply follows it.
    controller_.commitCalibration(
        record, [this, held = holdMessage(call), id = record.id](Result<void> committed) {
            saving_ = false;
            if (!committed) {
                sd_bus_reply_method_errorf(held.get(), api::kErrorStoreFailed, "%s",
                                           committed.error().message.c_str());
                return;
            }
            log::notice("Calibration {} saved by {}", id, owner_);
            (void)wizard_.finish();
            releaseOwnership();
            syncProperties();
            sd_bus_reply_method_return(held.get(), "");
        });
    return 1;
}

int WizardObject::cancel(sd_bus_message* call, sd_bus_error* error) {
    int r = checkOwner(call, error);
    if (r < 0)
        return r;
    if (saving_)
        return setBusError(error, api::kErrorBusy, "Failed to cancel: the result is being saved");
    log::info("Calibration cancelled by {}", owner_);
    wizard_.cancel();
    releaseOwnership();
    syncProperties();
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::exportCapture(sd_bus_message* call, sd_bus_error* error) {
    const char* path = nullptr;
    int r = sd_bus_message_read(call, "s", &path);
    if (r < 0)
        return r;
    if ((r = checkOwner(call, error)) < 0)
        return r;
    if (wizard_.capturedCount() == 0)
        return setBusError(error, api::kErrorInvalidState,
                           "Failed to export: no pose has been captured yet");
    Result<void> written = writeNewFile(path, formatCaptureJson(wizard_.exportCapture()));
    if (!written) {
        const char* name =
            written.error().code == -EINVAL ? api::kErrorInvalidArgs : SD_BUS_ERROR_FAILED;
        return setBusError(error, name, written.error().message);
    }
    log::info("Capture of {} poses exported to {}", wizard_.capturedCount(), path);
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::describePose(sd_bus_message* call, sd_bus_error* error) {
    uint32_t pose = 0;
    int r = sd_bus_message_read(call, "u", &pose);
    if (r < 0)
        return r;
    // Outside a session, the default design (what Start would use).
    std::optional<PoseSpec> spec = wizard_.describePose(pose);
    if (!spec && wizard_.state() == WizardState::Idle) {
        std::vector<PoseSpec> design = poseDesign(9);
        if (pose >= 1 && pose <= design.size())
            spec = design[pose - 1];
    }
    if (!spec)
        return setBusError(error, api::kErrorInvalidArgs,
                           fmt::format("No pose {} in a design of {} poses", pose,
                                       wizard_.poseCount() ? wizard_.poseCount() : 9u));
    sd_bus_message* raw = nullptr;
    r = sd_bus_message_new_method_return(call, &raw);
    SdBusMessagePtr reply(raw);
    if (r < 0)
        return r;
    const std::array<double, 3> d{spec->direction.x(), spec->direction.y(), spec->direction.z()};
    if ((r = sd_bus_message_append(raw, "ss", spec->label.c_str(), spec->instruction.c_str())) <
            0 ||
        (r = sd_bus_message_append_array(raw, 'd', d.data(), sizeof(d))) < 0)
        return r;
    return sd_bus_send(nullptr, raw, nullptr);
}

// Listener: the wizard's events as signals

void WizardObject::poseCaptured(unsigned pose) {
    log::info("Pose {} captured", pose);
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "PoseCaptured", "u", pose);
}

void WizardObject::poseRejected(unsigned pose, const std::string& reason) {
    log::info("Pose {} rejected: {}", pose, reason);
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "PoseRejected", "us", pose,
                       reason.c_str());
}

void WizardObject::progress(double fraction) {
    if (std::abs(fraction - signalledProgress_) < kProgressStep && fraction != 1 && fraction != 0)
        return;
    if (fraction == signalledProgress_)
        return;
    signalledProgress_ = fraction;
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "Progress", "d", fraction);
}

void WizardObject::finished(bool ok, const std::string& message) {
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "Finished", "bs", int(ok),
                       message.c_str());
}

} // namespace accel
