// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <vector>

#include <systemd/sd-bus.h>

namespace accel {

// PropertiesChanged for `properties` of `interface` on our object; nothing
// when the list is empty.  A failure to emit is logged, never fatal.
void emitPropertiesChanged(sd_bus* bus, const char* interface, std::vector<const char*> properties);

} // namespace accel
