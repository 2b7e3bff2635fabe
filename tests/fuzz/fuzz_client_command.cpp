// SPDX-License-Identifier: LGPL-2.1-or-later
// One command line from a readings-socket client.
#include <cstdint>
#include <string_view>

#include "stream/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    (void)accel::stream::parseCommand(text);
    return 0;
}
