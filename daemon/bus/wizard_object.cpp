// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/wizard_object.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string_view>

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

#include "api.h"
#include "base/log.h"
#include "bus/bus_error.h"
#include "bus/bus_message.h"
#include "bus/emit.h"
#include "bus/object_registration.h"
#include "bus/start_options.h"

namespace accel {

namespace {

// Progress is emitted in steps of this much, not once per sample.
constexpr double kProgressStep = 0.02;

// A method of one uint32 and an empty reply (Capture's pose, Extend's
// number of poses): `act` does it; its failure is the bus error.
template <typename Act>
int replyToUint32Call(sd_bus_message* call, sd_bus_error* error, Act act) {
    uint32_t value = 0;
    int r = sd_bus_message_read(call, "u", &value);
    if (r < 0)
        return r;
    if (Result<void> done = act(value); !done)
        return setBusError(error, done.error());
    return sd_bus_reply_method_return(call, "");
}

/*
 * ExportCapture writes into a file the caller opened (and so may write): the
 * daemon never opens a path a caller names, and the file lands where the
 * caller sees it, not in the service's private /tmp.  Only a regular file
 * opened for writing is taken: a pipe or socket nobody reads would stall
 * the loop.  The OS's failures are ErrorKind::Failed (what fail(code)
 * gives): errno is only their message, never what names the bus error.
 */
Result<void> writeToCallerFile(int fd, std::string_view contents) {
    struct stat st {};
    if (::fstat(fd, &st) < 0)
        return fail(-errno, fmt::format("Failed to export: {}", strerror(errno)));
    if (!S_ISREG(st.st_mode))
        return fail(ErrorKind::InvalidArgs,
                    "Failed to export: the descriptor must be a regular file");
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || (flags & O_ACCMODE) == O_RDONLY)
        return fail(ErrorKind::InvalidArgs, "Failed to export: the file must be open for writing");
    size_t done = 0;
    while (done < contents.size()) {
        ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return fail(-errno, fmt::format("Failed to export: {}", strerror(errno)));
        done += size_t(n);
    }
    if (::fsync(fd) < 0 && errno != EINVAL)
        return fail(-errno, fmt::format("Failed to export: {}", strerror(errno)));
    return {};
}

// The caller's unique bus name: how the session knows its callers.
std::string senderOf(sd_bus_message* call) {
    const char* sender = sd_bus_message_get_sender(call);
    return sender ? sender : "";
}

} // namespace

const sd_bus_vtable* WizardObject::vtable() {
    // Every method is UNPRIVILEGED for sd-bus: we decide (the session's
    // owner, uid 0 or polkit).
    static const sd_bus_vtable kMembers[] = {
        SD_BUS_METHOD_WITH_ARGS("Start", SD_BUS_ARGS("a{sv}", options), SD_BUS_NO_RESULT,
                                (&methodTrampoline<WizardObject, &WizardObject::start>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("Capture", SD_BUS_ARGS("u", pose), SD_BUS_NO_RESULT,
                                (&methodTrampoline<WizardObject, &WizardObject::capture>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("Extend", SD_BUS_ARGS("u", poses), SD_BUS_NO_RESULT,
                                (&methodTrampoline<WizardObject, &WizardObject::extend>),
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
        SD_BUS_METHOD_WITH_ARGS("ExportCapture", SD_BUS_ARGS("h", file), SD_BUS_NO_RESULT,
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
    };
    // The properties from their table, then the methods and the signals.
    static const std::vector<sd_bus_vtable> table =
        propertyVtable(wizardProperties(), &WizardObject::getProperty, kMembers);
    return table.data();
}

WizardObject::WizardObject(sd_bus* bus, CalibrationSession& session, PolkitAuthorizer& authorizer)
    : bus_(bus), session_(session), authorizer_(authorizer) {
    session_.setListener(this);
}

WizardObject::~WizardObject() {
    session_.setListener(nullptr);
}

Result<std::unique_ptr<WizardObject>> WizardObject::create(sd_bus* bus, CalibrationSession& session,
                                                           PolkitAuthorizer& authorizer) {
    std::unique_ptr<WizardObject> object(new WizardObject(bus, session, authorizer));
    Result<void> added = registerInterface(bus, api::kWizardInterface, "Wizard", vtable(),
                                           object.get(), object->slot_);
    if (!added)
        return std::unexpected(added.error());
    return object;
}

// Properties

int WizardObject::getProperty(sd_bus*, const char*, const char*, const char* property,
                              sd_bus_message* reply, void* userdata, sd_bus_error* error) noexcept {
    auto* self = static_cast<WizardObject*>(userdata);
    return guardCallback("Wizard property", [&] {
        return appendTableProperty(wizardProperties(), self->current(), property, reply, error);
    });
}

WizardView WizardObject::current() const {
    const CalibrationWizard& wizard = session_.wizard();
    return {wizard.state(),    wizard.pose(),    wizard.poseCount(),
            wizard.progress(), session_.owner(), wizard.lastError()};
}

void WizardObject::sessionChanged() {
    // The session ended or changed hands: stop watching the old owner.
    if (session_.owner() != tracked_) {
        track_.reset();
        tracked_.clear();
    }
    WizardView now = current();
    // Progress moves with every sample while capturing; announce steps.
    if (std::abs(now.progress - shown_.progress) < kProgressStep &&
        !(now.progress != shown_.progress && (now.progress == 0 || now.progress == 1)))
        now.progress = shown_.progress;
    const std::vector<const char*> changed = changedProperties(wizardProperties(), shown_, now);
    shown_ = now;
    emitPropertiesChanged(bus_, api::kWizardInterface, changed);
}

// Ownership

Result<void> WizardObject::trackOwner(sd_bus_message* call) {
    const char* sender = sd_bus_message_get_sender(call);
    if (!sender)
        return fail(ErrorKind::InvalidArgs, "Failed to start: the caller has no bus name");
    if (tracked_ == sender)
        return {};
    sd_bus_track* track = nullptr;
    int r = sd_bus_track_new(bus_, &track, &WizardObject::onOwnerGone, this);
    SdBusTrackPtr owned(track);
    if (r < 0)
        return fail(r, fmt::format("Failed to track the caller: {}", strerror(-r)));
    if ((r = sd_bus_track_add_sender(track, call)) < 0)
        return fail(r, fmt::format("Failed to track the caller: {}", strerror(-r)));
    track_ = std::move(owned);
    tracked_ = sender;
    return {};
}

int WizardObject::onOwnerGone(sd_bus_track*, void* userdata) noexcept {
    auto* self = static_cast<WizardObject*>(userdata);
    return guardCallback("owner disconnect", [&] {
        const std::string gone = self->tracked_;
        self->track_.reset();
        self->tracked_.clear();
        self->session_.callerLeft(gone);
        return 0;
    });
}

// Methods

int WizardObject::start(sd_bus_message* call, sd_bus_error* error) {
    // Arguments first, so that a bad call is answered the same for anyone.
    Result<OptionMap> map = readOptionMap(call);
    if (!map)
        return setBusError(error, map.error());
    Result<StartRequest> request = parseStartOptions(*map);
    if (!request)
        return setBusError(error, request.error());
    if (Result<void> allowed = session_.checkStart(senderOf(call)); !allowed)
        return setBusError(error, allowed.error());
    return authorizer_.authorize(call, error,
                                 [this, request = *request](sd_bus_message* m, sd_bus_error* e) {
                                     return startAuthorized(m, e, request);
                                 });
}

int WizardObject::startAuthorized(sd_bus_message* call, sd_bus_error* error,
                                  const StartRequest& request) {
    const std::string caller = senderOf(call);
    // Watched first, so that an owner who leaves at once ends its session.
    if (Result<void> tracked = trackOwner(call); !tracked)
        return setBusError(error, tracked.error());
    Result<void> started = session_.start(caller, request);
    if (!started) {
        sessionChanged(); // drops the track unless the caller owns a session
        return setBusError(error, started.error());
    }
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::capture(sd_bus_message* call, sd_bus_error* error) {
    return replyToUint32Call(call, error,
                             [&](uint32_t pose) { return session_.capture(senderOf(call), pose); });
}

int WizardObject::extend(sd_bus_message* call, sd_bus_error* error) {
    return replyToUint32Call(
        call, error, [&](uint32_t poses) { return session_.extend(senderOf(call), poses); });
}

int WizardObject::fit(sd_bus_message* call, sd_bus_error* error) {
    Result<std::string> report = session_.fit(senderOf(call));
    if (!report)
        return setBusError(error, report.error());
    sd_bus_message* raw = nullptr;
    int r = sd_bus_message_new_method_return(call, &raw);
    SdBusMessagePtr reply(raw);
    if (r < 0)
        return r;
    // One key: the report carries every figure (docs/dbus-api.md).
    if ((r = sd_bus_message_open_container(raw, 'a', "{sv}")) < 0 ||
        (r = appendDictString(raw, "report", *report)) < 0 ||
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
    // The write runs off the loop; the reply follows it.
    Result<void> saving =
        session_.save(senderOf(call), [held = holdMessage(call)](Result<void> saved) {
            if (!saved) {
                sd_bus_error e = SD_BUS_ERROR_NULL;
                setBusError(&e, saved.error());
                sd_bus_reply_method_error(held.get(), &e);
                sd_bus_error_free(&e);
                return;
            }
            sd_bus_reply_method_return(held.get(), "");
        });
    if (!saving)
        return setBusError(error, saving.error());
    return 1;
}

int WizardObject::cancel(sd_bus_message* call, sd_bus_error* error) {
    if (Result<void> cancelled = session_.cancel(senderOf(call)); !cancelled)
        return setBusError(error, cancelled.error());
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::exportCapture(sd_bus_message* call, sd_bus_error* error) {
    int fd = -1; // owned by the message
    int r = sd_bus_message_read(call, "h", &fd);
    if (r < 0)
        return r;
    Result<std::string> document = session_.exportCapture(senderOf(call));
    if (!document)
        return setBusError(error, document.error());
    if (Result<void> written = writeToCallerFile(fd, *document); !written)
        return setBusError(error, written.error());
    log::info("Capture of {} poses exported to {}'s file", session_.wizard().capturedCount(),
              senderOf(call));
    return sd_bus_reply_method_return(call, "");
}

int WizardObject::describePose(sd_bus_message* call, sd_bus_error* error) {
    uint32_t pose = 0;
    int r = sd_bus_message_read(call, "u", &pose);
    if (r < 0)
        return r;
    Result<PoseSpec> spec = session_.describePose(pose);
    if (!spec)
        return setBusError(error, spec.error());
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

// The session's events as signals

void WizardObject::poseCaptured(unsigned pose) {
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "PoseCaptured", "u", pose);
}

void WizardObject::poseRejected(unsigned pose, const std::string& reason) {
    sd_bus_emit_signal(bus_, api::kObjectPath, api::kWizardInterface, "PoseRejected", "us", pose,
                       busSafeText(reason).c_str());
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
                       busSafeText(message).c_str());
}

} // namespace accel
