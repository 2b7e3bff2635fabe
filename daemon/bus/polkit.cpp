// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/polkit.h"

#include <cerrno>
#include <cstring>

#include <fmt/core.h>

#include "api.h"
#include "base/log.h"
#include "bus/bus_error.h"
#include "bus/sender.h"

namespace accel {

namespace {

constexpr const char* kPolkitService = "org.freedesktop.PolicyKit1";
constexpr const char* kPolkitPath = "/org/freedesktop/PolicyKit1/Authority";
constexpr const char* kPolkitInterface = "org.freedesktop.PolicyKit1.Authority";
constexpr uint32_t kAllowUserInteraction = 1;
// An interactive authentication waits for a person; give them time.
constexpr uint64_t kInteractiveTimeoutUs = 5 * 60 * 1'000'000ULL;

// sd-bus could not build or send the question (r: its negative errno, for
// the message only): the caller gets Failed, a kind like every other error
// of this interface, not a name sd_bus_error_set_errno would derive from r.
int askFailed(sd_bus_error* error, int r) {
    return setBusError(error, ErrorKind::Failed,
                       fmt::format("Failed to ask polkit: {}", strerror(-r)));
}

} // namespace

PolkitAuthorizer::PolkitAuthorizer(sd_bus* bus, std::string action)
    : bus_(bus), action_(std::move(action)) {
}

PolkitAuthorizer::~PolkitAuthorizer() {
    // Calls still waiting for polkit are answered rather than left hanging.
    for (Pending& pending : pending_) {
        pending.slot.reset();
        sd_bus_reply_method_errorf(pending.call.get(), api::kErrorNotAuthorized,
                                   "Authorization not completed: the service is stopping");
    }
}

int PolkitAuthorizer::authorize(sd_bus_message* call, sd_bus_error* error, Continuation next) {
    Result<uid_t> uid = senderUid(call);
    if (!uid)
        return setBusError(error, api::kErrorNotAuthorized,
                           "Failed to identify the caller: " + uid.error().message);
    if (*uid == 0)
        return next(call, error);

    const char* sender = sd_bus_message_get_sender(call);
    if (!sender)
        return setBusError(error, api::kErrorNotAuthorized, "Caller has no bus name");

    // Bounded before anything is sent: see the class comment.
    size_t ofUid = 0;
    for (const Pending& p : pending_)
        ofUid += p.uid == *uid;
    if (ofUid >= kMaxPendingPerUid)
        return setBusError(error, ErrorKind::Busy,
                           fmt::format("An authorization for uid {} is already pending: wait for "
                                       "its answer",
                                       *uid));
    if (pending_.size() >= kMaxPending)
        return setBusError(error, ErrorKind::Busy,
                           "Too many authorizations are pending: try again in a moment");

    sd_bus_message* raw = nullptr;
    int r = sd_bus_message_new_method_call(bus_, &raw, kPolkitService, kPolkitPath,
                                           kPolkitInterface, "CheckAuthorization");
    SdBusMessagePtr query(raw);
    if (r < 0)
        return askFailed(error, r);

    const bool interactive = sd_bus_message_get_allow_interactive_authorization(call) > 0;
    // CheckAuthorization(in (sa{sv}) subject, in s action_id, in a{ss} details,
    //                    in u flags, in s cancellation_id)
    r = sd_bus_message_append(query.get(), "(sa{sv})sa{ss}us", "system-bus-name", 1, "name", "s",
                              sender, action_.c_str(), 0, interactive ? kAllowUserInteraction : 0u,
                              "");
    if (r < 0)
        return askFailed(error, r);

    pending_.emplace_back();
    Pending& pending = pending_.back();
    pending.owner = this;
    pending.uid = *uid;
    pending.self = std::prev(pending_.end());
    pending.call.reset(sd_bus_message_ref(call));
    pending.next = std::move(next);

    sd_bus_slot* slot = nullptr;
    r = sd_bus_call_async(bus_, &slot, query.get(), &PolkitAuthorizer::onReply, &pending,
                          interactive ? kInteractiveTimeoutUs : 0);
    if (r < 0) {
        pending_.erase(pending.self);
        return askFailed(error, r);
    }
    pending.slot.reset(slot);
    log::debug("Asked polkit whether {} may {}", sender, action_);
    return 1;
}

int PolkitAuthorizer::onReply(sd_bus_message* reply, void* userdata, sd_bus_error*) noexcept {
    auto* pending = static_cast<Pending*>(userdata);
    return guardCallback("polkit reply", [&] { return pending->owner->finish(*pending, reply); });
}

int PolkitAuthorizer::finish(Pending& pending, sd_bus_message* reply) {
    // Take the entry out of the list first: the continuation may start new
    // authorizations.  sd-bus holds its own reference to the slot while this
    // callback runs, so dropping ours when `done` goes out of scope is safe.
    Pending done = std::move(pending);
    pending_.erase(done.self);
    sd_bus_message* call = done.call.get();
    const char* sender = sd_bus_message_get_sender(call);

    bool authorized = false;
    std::string why;
    if (sd_bus_message_is_method_error(reply, nullptr)) {
        const sd_bus_error* e = sd_bus_message_get_error(reply);
        why = std::string("polkit is not available (") + (e && e->name ? e->name : "?") + ")";
    } else {
        int isAuthorized = 0, isChallenge = 0;
        int r = sd_bus_message_enter_container(reply, 'r', "bba{ss}");
        if (r >= 0)
            r = sd_bus_message_read(reply, "bb", &isAuthorized, &isChallenge);
        if (r < 0)
            why = std::string("unreadable polkit reply: ") + strerror(-r);
        else if (isAuthorized)
            authorized = true;
        else if (isChallenge)
            why = "interactive authentication required";
        else
            why = "polkit denied it";
    }

    if (!authorized) {
        log::notice("Refused {} to {}: {}", action_, sender ? sender : "?", why);
        return sd_bus_reply_method_errorf(call, api::kErrorNotAuthorized,
                                          "Not authorized to %s: %s", action_.c_str(), why.c_str());
    }

    log::debug("polkit allowed {} to {}", sender ? sender : "?", action_);
    sd_bus_error error = SD_BUS_ERROR_NULL;
    int r = done.next(call, &error);
    if (r < 0) {
        // A handler names its error (setBusError); one that returned a bare
        // errno still answers with a kind, never a name derived from errno.
        if (!sd_bus_error_is_set(&error))
            setBusError(&error, ErrorKind::Failed,
                        fmt::format("Failed to {}: {}", action_, strerror(-r)));
        r = sd_bus_reply_method_error(call, &error);
    }
    sd_bus_error_free(&error);
    return r;
}

} // namespace accel
