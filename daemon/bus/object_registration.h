// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "base/sd_ptr.h"

namespace accel {

/*
 * Adds one interface of the daemon's one object (api::kObjectPath): the
 * Sensor's and the Wizard's create() both register this way.  `userdata` is
 * what the vtable's callbacks get; the slot, which removes the interface
 * when it goes, lands in `slot`.  `name` ("Sensor") is for the error.
 */
Result<void> registerInterface(sd_bus* bus, const char* interface, const char* name,
                               const sd_bus_vtable* vtable, void* userdata, SdBusSlotPtr& slot);

} // namespace accel
