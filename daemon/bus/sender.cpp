// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/sender.h"

#include <cerrno>
#include <cstring>

#include "base/sd_ptr.h"

namespace accel {

Result<uid_t> senderUid(sd_bus_message* message) {
    sd_bus_creds* raw = nullptr;
    // AUGMENT: on dbus-daemon the message carries no credentials, so sd-bus
    // asks the bus driver (GetConnectionCredentials) for the sender's.
    int r = sd_bus_query_sender_creds(
        message, SD_BUS_CREDS_EUID | SD_BUS_CREDS_UID | SD_BUS_CREDS_AUGMENT, &raw);
    SdBusCredsPtr creds(raw);
    if (r < 0)
        return fail(r, std::string("Failed to query the caller's credentials: ") + strerror(-r));
    uid_t uid = 0;
    r = sd_bus_creds_get_euid(creds.get(), &uid);
    // sd-bus plumbing, not an error's name: -ENODATA says the effective uid
    // was not sent, and dbus-daemon's UnixUserID is SO_PEERCRED's, i.e. the
    // effective one.  A failure here reaches the bus as NotAuthorized
    // (PolkitAuthorizer::authorize), whatever r was.
    if (r == -ENODATA)
        r = sd_bus_creds_get_uid(creds.get(), &uid);
    if (r < 0)
        return fail(r, std::string("Failed to read the caller's uid: ") + strerror(-r));
    return uid;
}

} // namespace accel
