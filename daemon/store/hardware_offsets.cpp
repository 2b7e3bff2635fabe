// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/hardware_offsets.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "base/number_format.h"
#include "base/text_escape.h"
#include "fit/gravity.h"
#include "store/ini_document.h"

namespace accel {

namespace {

// One register unit is 1/2048 g (the +-16 g format) and the driver's
// in_accel_scale is kStandardGravity / (16384 >> fs) m/s^2 per count, printed with six
// decimals: the ratio is 8 >> fs to within 0.1 %.
constexpr double kRegisterUnit = kStandardGravity / 2048; // m/s^2
constexpr int32_t kRegisterMin = std::numeric_limits<int16_t>::min();
constexpr int32_t kRegisterMax = std::numeric_limits<int16_t>::max();

// The nearest value in [min, max] whose bit 0 is `bit0`.
int32_t clampKeepingBit0(int64_t value, int32_t bit0) {
    int64_t lo = kRegisterMin + ((kRegisterMin & 1) != bit0 ? 1 : 0);
    int64_t hi = kRegisterMax - ((kRegisterMax & 1) != bit0 ? 1 : 0);
    return int32_t(std::clamp(value, lo, hi));
}

} // namespace

std::optional<int> offsetRegisterCounts(double scale) {
    if (!std::isfinite(scale) || !(scale > 0))
        return std::nullopt;
    const double ratio = kRegisterUnit / scale;
    for (int counts : {8, 4, 2, 1})
        if (std::abs(ratio - counts) < 0.01 * counts)
            return counts;
    return std::nullopt;
}

Vec3 offsetAtRegisters(const Vec3& O, double scale, const OffsetRegisters& at,
                       const OffsetRegisters& now) {
    const std::optional<int> counts = offsetRegisterCounts(scale);
    if (!counts)
        return O;
    Vec3 result = O;
    for (int i = 0; i < 3; ++i)
        result[i] += double(int64_t(now[size_t(i)]) - at[size_t(i)]) * *counts * scale;
    return result;
}

Result<OffsetSplit> splitOffset(const Vec3& O, double scale, const OffsetRegisters& factory) {
    const std::optional<int> counts = offsetRegisterCounts(scale);
    if (!counts)
        return fail(-EINVAL, fmt::format("in_accel_scale {} is none of the four full-scale "
                                         "ranges whose offset-register unit is known",
                                         formatDouble(scale)));
    if (!O.allFinite())
        return fail(-EINVAL, "the offset is not finite");
    OffsetSplit split;
    for (size_t i = 0; i < 3; ++i) {
        // Steps of two units: bit 0 stays the factory's.
        const double units = -O[Eigen::Index(i)] / scale / *counts;
        const double pairs = std::round(units / 2);
        const int64_t delta = std::abs(pairs) < 1e6 ? int64_t(pairs) * 2 : 0;
        split.written[i] = clampKeepingBit0(int64_t(factory[i]) + delta, factory[i] & 1);
    }
    split.residual = offsetAtRegisters(O, scale, factory, split.written);
    return split;
}

std::string formatOffsetRegisters(const OffsetRegisters& registers) {
    return fmt::format("{} {} {}", registers[0], registers[1], registers[2]);
}

Result<OffsetRegisters> parseOffsetRegisters(std::string_view text) {
    const std::vector<std::string_view> words = splitWords(text);
    if (words.size() != 3)
        return fail(-EBADMSG, fmt::format("expected 3 register values, got {}", words.size()));
    OffsetRegisters registers{};
    for (size_t i = 0; i < 3; ++i) {
        std::optional<long long> value = parseInteger(words[i]);
        if (!value || *value < kRegisterMin || *value > kRegisterMax)
            return fail(-EBADMSG, fmt::format("'{}' is not a register value in [{}, {}]",
                                              escapeControl(words[i]), kRegisterMin, kRegisterMax));
        registers[i] = int32_t(*value);
    }
    return registers;
}

Result<void> assignHardwareOffsetsField(HardwareOffsets& offsets, std::string_view key,
                                        std::string_view value) {
    OffsetRegisters* target = key == "factory"   ? &offsets.factory
                              : key == "written" ? &offsets.written
                                                 : nullptr;
    if (!target)
        return fail(-EBADMSG, fmt::format("unknown key '{}' in [{}]", escapeControl(key),
                                          kHardwareOffsetsSection));
    Result<OffsetRegisters> registers = parseOffsetRegisters(value);
    if (!registers)
        return fail(registers.error(), key);
    *target = *registers;
    return {};
}

Result<void> validateHardwareOffsets(const HardwareOffsets& offsets) {
    for (size_t i = 0; i < 3; ++i) {
        for (int32_t v : {offsets.factory[i], offsets.written[i]})
            if (v < kRegisterMin || v > kRegisterMax)
                return fail(-EINVAL, fmt::format("offset register {} is out of int16", v));
        if ((offsets.written[i] & 1) != (offsets.factory[i] & 1))
            return fail(-EINVAL,
                        fmt::format("[{}] written {} changes bit 0 of the factory value {} "
                                    "(reserved by the chip)",
                                    kHardwareOffsetsSection, offsets.written[i],
                                    offsets.factory[i]));
    }
    return {};
}

void appendHardwareOffsets(std::string& out, const HardwareOffsets& offsets) {
    out += fmt::format("\n[{}]\n", kHardwareOffsetsSection);
    out += "# in_accel_{x,y,z}_calibbias: the chip's offset registers as found, and as\n"
           "# accelcald set them (O above is what remains with these written).\n";
    out += fmt::format("factory = {}\n", formatOffsetRegisters(offsets.factory));
    out += fmt::format("written = {}\n", formatOffsetRegisters(offsets.written));
}

} // namespace accel
