// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <list>
#include <string>

#include <sys/types.h>
#include <systemd/sd-bus.h>

#include "base/sd_ptr.h"

namespace accel {

/*
 * Asynchronous polkit authorization with a deferred reply.
 *
 * systemd's own helper (bus_verify_polkit_async) is internal to systemd, so
 * this is the small part of it we need: uid 0 passes at once; any other
 * caller is checked with org.freedesktop.PolicyKit1.Authority
 * CheckAuthorization, without blocking the bus.  The method call is kept
 * (referenced) until polkit answers, then either the continuation runs and
 * replies, or the call gets Error.NotAuthorized.  No polkit on the bus means
 * no authorization: deny.
 *
 * Checks in flight are bounded, so that a flood of (interactive) calls can
 * neither pile up here nor push the daemon's connection to the bus's limit
 * of pending replies (128 by default), past which polkit could not be asked
 * for anyone: one per uid, kMaxPending in all; other calls get Error.Busy
 * at once.
 */
class PolkitAuthorizer {
public:
    // Completes an authorized call: like an sd-bus method handler it replies
    // (returns >= 0) or fills `error` and returns a negative errno.
    using Continuation = std::function<int(sd_bus_message* call, sd_bus_error* error)>;

    static constexpr size_t kMaxPending = 16;
    static constexpr size_t kMaxPendingPerUid = 1;

    PolkitAuthorizer(sd_bus* bus, std::string action);
    ~PolkitAuthorizer();
    PolkitAuthorizer(const PolkitAuthorizer&) = delete;
    PolkitAuthorizer& operator=(const PolkitAuthorizer&) = delete;

    /*
     * Call from a method handler and return its result: runs `next` now for
     * uid 0, otherwise asks polkit and returns 1 (the reply follows later).
     */
    int authorize(sd_bus_message* call, sd_bus_error* error, Continuation next);

    size_t pendingCount() const { return pending_.size(); }

private:
    struct Pending {
        PolkitAuthorizer* owner = nullptr;
        uid_t uid = 0;
        SdBusMessagePtr call;
        SdBusSlotPtr slot;
        Continuation next;
        std::list<Pending>::iterator self;
    };

    static int onReply(sd_bus_message* reply, void* userdata, sd_bus_error* error) noexcept;
    int finish(Pending& pending, sd_bus_message* reply);

    sd_bus* bus_;
    std::string action_;
    std::list<Pending> pending_;
};

} // namespace accel
