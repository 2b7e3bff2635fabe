// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/scan_element.h"

namespace accel {

std::optional<ScanElement> ScanElement::fromFormat(unsigned storageBits, unsigned bits,
                                                   unsigned shift, bool bigEndian, bool isSigned) {
    if (storageBits != 16 && storageBits != 32 && storageBits != 64)
        return std::nullopt;
    if (bits == 0 || bits > storageBits || shift >= storageBits || shift + bits > storageBits)
        return std::nullopt;
    ScanElement e;
    e.storageBytes_ = storageBits / 8;
    e.bits_ = bits;
    e.shift_ = shift;
    e.bigEndian_ = bigEndian;
    e.isSigned_ = isSigned;
    return e;
}

} // namespace accel
