// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/encoded_batch.h"

namespace accel::stream {

namespace {
constexpr unsigned kRawBit = 1, kBinaryBit = 2, kTempBit = 4, kGyroBit = 8, kGyroRawBit = 16;
} // namespace

Encoding encodingFor(WireFormat format, bool raw, bool temp, bool gyro, bool gyroRaw) {
    return static_cast<Encoding>(
        (raw ? kRawBit : 0) | (format == WireFormat::Binary ? kBinaryBit : 0) |
        (temp ? kTempBit : 0) | (gyro || gyroRaw ? kGyroBit : 0) | (gyroRaw ? kGyroRawBit : 0));
}

void EncodedBatch::reset(std::span<const Reading> readings) {
    readings_ = readings;
    // Buffers keep their capacity: steady state allocates nothing.
    for (Encoded& encoded : encoded_)
        encoded.valid = false;
}

std::string_view EncodedBatch::records(Encoding encoding, size_t begin, size_t end) {
    Encoded& encoded = encoded_[static_cast<unsigned>(encoding)];
    if (!encoded.valid)
        encode(encoding, encoded);
    const size_t from = encoded.offsets[begin];
    return std::string_view(encoded.bytes).substr(from, encoded.offsets[end] - from);
}

void EncodedBatch::encode(Encoding encoding, Encoded& encoded) {
    const auto bits = static_cast<unsigned>(encoding);
    const bool raw = bits & kRawBit;
    const bool binary = bits & kBinaryBit;
    const bool temp = bits & kTempBit;
    const bool gyro = bits & kGyroBit;
    const bool gyroRaw = bits & kGyroRawBit;
    encoded.bytes.clear();
    encoded.offsets.clear();
    encoded.offsets.push_back(0);
    for (const Reading& reading : readings_) {
        if (binary)
            appendAccelBinary(encoded.bytes, reading, raw, temp, gyro, gyroRaw);
        else
            appendAccelJson(encoded.bytes, reading, raw, temp, gyro, gyroRaw);
        encoded.offsets.push_back(encoded.bytes.size());
    }
    encoded.valid = true;
    recordsEncoded_ += readings_.size();
}

} // namespace accel::stream
