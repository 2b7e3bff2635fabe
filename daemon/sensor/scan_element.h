// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>

namespace accel {

/*
 * Where one scan element sits in a buffer record and how it is encoded, as
 * its scan_elements/<channel>_type says ("be:s16/16>>0": big-endian, signed,
 * 16 bits used of 16 stored, shifted right by 0), decoded without libiio.
 *
 * Why not iio_channel_convert(): it looks the channel's format up and moves
 * the element byte by byte at every call, which was a fifth of accelcald's
 * instructions at 1 kHz (docs/benchmarks.md, "## wake-up").  The format
 * cannot change while a buffer exists, so it is read once, when the buffer
 * is created, and each element is then one load, a byte swap and two shifts.
 */
class ScanElement {
public:
    // Storage of 16, 32 or 64 bits, 1 to `storageBits` bits used, and a shift
    // that keeps them inside the storage; anything else is no layout this
    // decoder (or the kernel) produces: nullopt.
    static std::optional<ScanElement> fromFormat(unsigned storageBits, unsigned bits,
                                                 unsigned shift, bool bigEndian, bool isSigned);

    // The element's byte offset in a record.
    ptrdiff_t offset() const { return offset_; }
    void setOffset(ptrdiff_t offset) { offset_ = offset; }

    // The element of the record at `record` (offset applied), as a host
    // integer: sign-extended from its used bits when signed.
    int64_t decode(const uint8_t* record) const {
        const uint8_t* p = record + offset_;
        uint64_t raw;
        switch (storageBytes_) {
        case 2:
            raw = load<uint16_t>(p);
            break;
        case 4:
            raw = load<uint32_t>(p);
            break;
        default:
            raw = load<uint64_t>(p);
            break;
        }
        raw >>= shift_;
        // Up to `bits` kept; then the sign bit moved to bit 63 and back.
        const unsigned unused = 64 - bits_;
        if (isSigned_)
            return static_cast<int64_t>(raw << unused) >> unused;
        return static_cast<int64_t>((raw << unused) >> unused);
    }

private:
    ScanElement() = default;

    template <typename T>
    T load(const uint8_t* p) const {
        T v;
        std::memcpy(&v, p, sizeof v); // records are not aligned for every element
        const bool swap = bigEndian_ != (std::endian::native == std::endian::big);
        return swap ? std::byteswap(v) : v;
    }

    ptrdiff_t offset_ = 0;
    unsigned storageBytes_ = 2;
    unsigned bits_ = 16;
    unsigned shift_ = 0;
    bool bigEndian_ = false;
    bool isSigned_ = true;
};

} // namespace accel
