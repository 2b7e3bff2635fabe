// SPDX-License-Identifier: LGPL-2.1-or-later
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "sensor/scan_element.h"

namespace accel {
namespace {

// Eight bytes whatever the element's storage, as in a real record (and so
// that no load of a wider storage runs past the test's array).
using Record = std::array<uint8_t, 8>;

ScanElement element(unsigned storage, unsigned bits, unsigned shift, bool be, bool isSigned) {
    std::optional<ScanElement> e = ScanElement::fromFormat(storage, bits, shift, be, isSigned);
    EXPECT_TRUE(e) << storage << " " << bits << " " << shift;
    return e.value_or(*ScanElement::fromFormat(16, 16, 0, false, true));
}

// The kernel's definition (Documentation/ABI/testing/sysfs-bus-iio,
// scan_elements/*_type), one bit at a time: the stored integer assembled
// from its bytes in the stated order, shifted right, the low `bits` kept,
// sign-extended when signed.  Independent of ScanElement's arithmetic.
int64_t referenceDecode(const uint8_t* p, unsigned storage, unsigned bits, unsigned shift, bool be,
                        bool isSigned) {
    const unsigned bytes = storage / 8;
    std::vector<int> bit(storage);
    for (unsigned b = 0; b < storage; ++b) {
        unsigned byte = be ? bytes - 1 - b / 8 : b / 8;
        bit[b] = (p[byte] >> (b % 8)) & 1;
    }
    uint64_t value = 0;
    for (unsigned b = 0; b < bits; ++b)
        if (bit[shift + b])
            value |= uint64_t(1) << b;
    if (isSigned && bits < 64 && bit[shift + bits - 1])
        value |= ~uint64_t(0) << bits; // the sign bit repeated above the used bits
    return static_cast<int64_t>(value);
}

TEST(ScanElement, Mpu6050AccelIsBigEndianSigned16) {
    ScanElement e = element(16, 16, 0, true, true);
    const Record minus200{0xff, 0x38}, max{0x7f, 0xff}, min{0x80, 0x00};
    EXPECT_EQ(e.decode(minus200.data()), -200);
    EXPECT_EQ(e.decode(max.data()), 32767);
    EXPECT_EQ(e.decode(min.data()), -32768);
}

TEST(ScanElement, TimestampIsLittleEndianSigned64) {
    ScanElement e = element(64, 64, 0, false, true);
    const int64_t t = 1'734'400'000'123'456'789;
    std::array<uint8_t, 8> bytes;
    for (size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = uint8_t(uint64_t(t) >> (8 * i));
    EXPECT_EQ(e.decode(bytes.data()), t);
}

TEST(ScanElement, ShiftedElementsDropTheBitsAroundThem) {
    // le:s10/16>>2 with junk in the two low bits and the four high ones.
    ScanElement e = element(16, 10, 2, false, true);
    const uint16_t five = 0xf000 | (5 << 2) | 0x3;
    const Record bytes{uint8_t(five), uint8_t(five >> 8)};
    EXPECT_EQ(e.decode(bytes.data()), 5);
    // Its sign bit is bit 11 of the storage.
    const uint16_t minusOne = (0x3ff << 2);
    const Record neg{uint8_t(minusOne), uint8_t(minusOne >> 8)};
    EXPECT_EQ(e.decode(neg.data()), -1);
}

TEST(ScanElement, UnsignedIsNotSignExtended) {
    ScanElement e = element(16, 12, 4, true, false);
    const Record all{0xff, 0xf0};
    EXPECT_EQ(e.decode(all.data()), 4095);
}

TEST(ScanElement, OffsetSelectsTheElementInTheRecord) {
    ScanElement e = element(32, 24, 0, false, true);
    e.setOffset(4);
    const std::array<uint8_t, 12> record{0xaa, 0xbb, 0xcc, 0xdd, 0x00, 0x00, 0x80, 0x00};
    EXPECT_EQ(e.offset(), 4);
    EXPECT_EQ(e.decode(record.data()), -8388608);
}

TEST(ScanElement, RefusesLayoutsNoDriverProduces) {
    EXPECT_FALSE(ScanElement::fromFormat(8, 8, 0, false, true));   // storage not decoded here
    EXPECT_FALSE(ScanElement::fromFormat(24, 24, 0, false, true)); // no such storage
    EXPECT_FALSE(ScanElement::fromFormat(16, 0, 0, false, true));
    EXPECT_FALSE(ScanElement::fromFormat(16, 17, 0, false, true));
    EXPECT_FALSE(ScanElement::fromFormat(16, 12, 16, false, true));
    EXPECT_FALSE(ScanElement::fromFormat(16, 12, 5, false, true)); // 5 + 12 > 16
    EXPECT_FALSE(ScanElement::fromFormat(64, 64, 64, false, true));
    EXPECT_TRUE(ScanElement::fromFormat(16, 12, 4, false, true));
    EXPECT_TRUE(ScanElement::fromFormat(64, 1, 63, true, false));
}

TEST(ScanElement, AgreesWithTheKernelsDefinitionOnEveryLayout) {
    std::mt19937_64 rng(17);
    size_t layouts = 0;
    for (unsigned storage : {16u, 32u, 64u})
        for (unsigned bits = 1; bits <= storage; ++bits)
            for (unsigned shift = 0; shift + bits <= storage; shift += 3)
                for (bool be : {false, true})
                    for (bool isSigned : {false, true}) {
                        ScanElement e = element(storage, bits, shift, be, isSigned);
                        ++layouts;
                        for (int i = 0; i < 8; ++i) {
                            uint64_t r = rng();
                            std::array<uint8_t, 8> bytes;
                            for (size_t b = 0; b < bytes.size(); ++b)
                                bytes[b] = uint8_t(r >> (8 * b));
                            ASSERT_EQ(
                                e.decode(bytes.data()),
                                referenceDecode(bytes.data(), storage, bits, shift, be, isSigned))
                                << (be ? "be:" : "le:") << (isSigned ? 's' : 'u') << bits << "/"
                                << storage << ">>" << shift;
                        }
                    }
    EXPECT_GT(layouts, 1000u);
}

} // namespace
} // namespace accel
