// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sensor/reading.h"
#include "stream/protocol.h"

namespace accel::stream {

// The ways a reading goes on the wire: bit 0 raw, bit 1 binary, bit 2 temp,
// bit 3 gyro, bit 4 gyro_raw (always with bit 3: it brings the gyro along).
enum class Encoding : unsigned {
    Json,
    JsonRaw,
    Binary,
    BinaryRaw,
    JsonTemp,
    JsonRawTemp,
    BinaryTemp,
    BinaryRawTemp,
    JsonGyro,
    JsonRawGyro,
    BinaryGyro,
    BinaryRawGyro,
    JsonTempGyro,
    JsonRawTempGyro,
    BinaryTempGyro,
    BinaryRawTempGyro,
    // 16 + each of the gyro ones above: the gyro uncorrected as well.
    JsonGyroRaw = 24,
    JsonRawGyroRaw,
    BinaryGyroRaw,
    BinaryRawGyroRaw,
    JsonTempGyroRaw,
    JsonRawTempGyroRaw,
    BinaryTempGyroRaw,
    BinaryRawTempGyroRaw,
};
inline constexpr size_t kEncodingCount = 32;

Encoding encodingFor(WireFormat format, bool raw, bool temp = false, bool gyro = false,
                     bool gyroRaw = false);

/*
 * The readings of one publish() call, encoded lazily: the first client that
 * wants an encoding has the whole batch encoded in it once; every other
 * client copies bytes.  Encoding cost is per format, not per client.
 */
class EncodedBatch {
public:
    // `readings` must stay valid until the next reset().
    void reset(std::span<const Reading> readings);
    size_t size() const { return readings_.size(); }

    // The bytes of readings [begin, end) in `encoding`, contiguous.
    std::string_view records(Encoding encoding, size_t begin, size_t end);

    // Readings encoded since construction, all encodings together (for tests
    // and statistics).
    uint64_t recordsEncoded() const { return recordsEncoded_; }

private:
    struct Encoded {
        bool valid = false;
        std::string bytes;
        std::vector<size_t> offsets; // size() + 1 entries
    };
    void encode(Encoding encoding, Encoded& encoded);

    std::span<const Reading> readings_;
    std::array<Encoded, kEncodingCount> encoded_;
    uint64_t recordsEncoded_ = 0;
};

} // namespace accel::stream
