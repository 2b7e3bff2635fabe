// SPDX-License-Identifier: LGPL-2.1-or-later
// The calibration store's text format: anything it accepts is valid and
// round-trips exactly.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "store/calibration_store.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto record = accel::parseCalibration(text);
    if (!record)
        return 0;
    if (!accel::validateCalibration(*record, std::nullopt))
        std::abort(); // parseCalibration must only return valid records
    const std::string written = accel::formatCalibration(*record);
    auto again = accel::parseCalibration(written);
    if (!again || accel::formatCalibration(*again) != written)
        std::abort();
    return 0;
}
