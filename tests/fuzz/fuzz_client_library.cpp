// SPDX-License-Identifier: LGPL-2.1-or-later
// What a daemon (or anything listening at the address) sends to libaccelcal:
// the first byte chooses the client's settings, the rest is the stream.
#include <cstddef>
#include <cstdint>

extern "C" int accelcal_fuzz_feed(const uint8_t* data, size_t size);

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    accelcal_fuzz_feed(data, size);
    return 0;
}
