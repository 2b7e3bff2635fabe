// SPDX-License-Identifier: LGPL-2.1-or-later
// accelcald.conf (INI through inih) and the settings it carries.
#include <cstdint>
#include <string_view>

#include "store/daemon_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    (void)accel::parseDaemonConfig(text, "fuzz.conf");
    return 0;
}
