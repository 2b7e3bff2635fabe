// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/emit.h"

#include <cstring>

#include "api.h"
#include "base/log.h"

namespace accel {

void emitPropertiesChanged(sd_bus* bus, const char* interface,
                           std::vector<const char*> properties) {
    if (properties.empty() || !bus)
        return;
    properties.push_back(nullptr);
    int r = sd_bus_emit_properties_changed_strv(bus, api::kObjectPath, interface,
                                                const_cast<char**>(properties.data()));
    if (r < 0)
        log::warning("Failed to emit PropertiesChanged on {}: {}, ignoring", interface,
                     strerror(-r));
}

} // namespace accel
