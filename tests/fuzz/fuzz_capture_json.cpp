// SPDX-License-Identifier: LGPL-2.1-or-later
// The accelcal-capture/1 JSON parser, and the round trip of what it accepts.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "capture/capture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto capture = accel::parseCaptureJson(text);
    if (!capture)
        return 0;
    // Whatever the parser accepts must be written and read back.
    auto again = accel::parseCaptureJson(accel::formatCaptureJson(*capture));
    if (!again || again->poses.size() != capture->poses.size())
        std::abort();
    // The optional per-pose temperature comes back exactly, or stays absent.
    for (size_t i = 0; i < capture->poses.size(); ++i)
        if (again->poses[i].temperatureC != capture->poses[i].temperatureC)
            std::abort();
    return 0;
}
