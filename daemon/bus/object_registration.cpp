// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/object_registration.h"

#include <cstring>
#include <string>

#include "api.h"

namespace accel {

Result<void> registerInterface(sd_bus* bus, const char* interface, const char* name,
                               const sd_bus_vtable* vtable, void* userdata, SdBusSlotPtr& slot) {
    sd_bus_slot* raw = nullptr;
    const int r =
        sd_bus_add_object_vtable(bus, &raw, api::kObjectPath, interface, vtable, userdata);
    if (r < 0)
        return fail(r,
                    std::string("Failed to register the ") + name + " interface: " + strerror(-r));
    slot.reset(raw);
    return {};
}

} // namespace accel
