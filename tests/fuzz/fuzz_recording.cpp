// SPDX-License-Identifier: LGPL-2.1-or-later
// Continuous recordings (CSV / whitespace text) and the still-interval search
// that turns them into poses.
#include <cstdint>
#include <string_view>

#include "capture/capture.h"
#include "capture/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto recording = accel::parseRecording(text);
    if (!recording)
        return 0;
    // Keep each run short: the interval search is linear, but libFuzzer
    // would otherwise spend its time on huge inputs.
    if (recording->counts.size() > 20000)
        return 0;
    (void)accel::captureFromRecording(*recording, accel::kMpu6050Scale2g,
                                      accel::intervalOptionsFor(*recording));
    return 0;
}
