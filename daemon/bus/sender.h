// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <sys/types.h>
#include <systemd/sd-bus.h>

#include "base/result.h"

namespace accel {

// The effective uid of the peer that sent `message`, as the bus driver
// reports it (never trusted from the message itself).
Result<uid_t> senderUid(sd_bus_message* message);

} // namespace accel
