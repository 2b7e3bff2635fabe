// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/iio_text.h"

#include <cerrno>
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "base/number_format.h"

namespace accel {

namespace {

Result<double> parsePositive(std::string_view text, std::string_view what) {
    std::optional<double> value = parseDouble(text);
    if (!value || !(*value > 0))
        return fail(-EINVAL, fmt::format("Invalid {} '{}': not a positive number", what, text));
    return *value;
}

} // namespace

Result<double> parseIioScale(std::string_view text) {
    return parsePositive(text, "in_accel_scale");
}

Result<std::vector<double>> parseIioScaleList(std::string_view text) {
    constexpr size_t kMaxScales = 32;
    std::vector<double> scales;
    size_t pos = 0;
    while (pos < text.size()) {
        if (text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\n') {
            ++pos;
            continue;
        }
        size_t end = text.find_first_of(" \t\n", pos);
        std::string_view item = text.substr(pos, end == std::string_view::npos ? end : end - pos);
        std::optional<double> value = parseDouble(item);
        if (!value || !(*value > 0) || scales.size() == kMaxScales)
            return fail(-EINVAL,
                        fmt::format("Invalid in_accel_scale_available '{}'", printableAttr(text)));
        scales.push_back(*value);
        if (end == std::string_view::npos)
            break;
        pos = end;
    }
    if (scales.empty())
        return fail(-EINVAL, "Invalid in_accel_scale_available: empty");
    return scales;
}

bool isListedScale(double scale, std::span<const double> available) {
    for (double s : available)
        if (std::abs(scale - s) <= 1e-6 * s)
            return true;
    return false;
}

std::string printableAttr(std::string_view text) {
    constexpr size_t kMaxBytes = 64;
    std::string out;
    for (size_t i = 0; i < text.size() && i < kMaxBytes; ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c >= 0x20 && c < 0x7f && c != '\\')
            out += char(c);
        else
            out += fmt::format("\\x{:02x}", c);
    }
    if (text.size() > kMaxBytes)
        out += "...";
    return out;
}

Result<double> parseIioFrequency(std::string_view text) {
    return parsePositive(text, "sampling_frequency");
}

Result<std::array<double, 9>> parseMountMatrix(std::string_view text) {
    std::array<double, 9> m{};
    size_t count = 0;
    size_t pos = 0;
    while (pos <= text.size()) {
        size_t end = text.find_first_of(",;", pos);
        std::string_view item = text.substr(pos, end == std::string_view::npos ? end : end - pos);
        std::optional<double> value = parseDouble(item);
        if (!value || count == m.size())
            return fail(-EINVAL, fmt::format("Invalid in_accel_mount_matrix '{}'", text));
        // Rows end in ';', columns in ','.
        bool rowEnd = end == std::string_view::npos || text[end] == ';';
        if (rowEnd != (count % 3 == 2))
            return fail(-EINVAL, fmt::format("Invalid in_accel_mount_matrix '{}'", text));
        m[count++] = *value;
        if (end == std::string_view::npos)
            break;
        pos = end + 1;
    }
    if (count != m.size())
        return fail(-EINVAL, fmt::format("Invalid in_accel_mount_matrix '{}'", text));
    return m;
}

Result<double> parseIioTemperatureOffset(std::string_view text) {
    constexpr double kMaxOffset = 1e6;
    std::optional<double> value = parseDouble(text);
    if (!value || !(std::abs(*value) <= kMaxOffset))
        return fail(-EINVAL, fmt::format("Invalid in_temp_offset '{}': not a number within +-{}",
                                         printableAttr(text), kMaxOffset));
    return *value;
}

Result<double> parseIioTemperatureScale(std::string_view text) {
    constexpr double kMaxScale = 1e4;
    std::optional<double> value = parseDouble(text);
    if (!value || !(*value > 0 && *value <= kMaxScale))
        return fail(-EINVAL, fmt::format("Invalid in_temp_scale '{}': not a number in (0, {}]",
                                         printableAttr(text), kMaxScale));
    return *value;
}

Result<unsigned> iioDeviceNumber(std::string_view id) {
    constexpr std::string_view prefix = "iio:device";
    if (!id.starts_with(prefix))
        return fail(-EINVAL, fmt::format("Not an IIO device id: '{}'", id));
    std::optional<long long> n = parseInteger(id.substr(prefix.size()));
    if (!n || *n < 0 || *n > 1'000'000)
        return fail(-EINVAL, fmt::format("Not an IIO device id: '{}'", id));
    return static_cast<unsigned>(*n);
}

} // namespace accel
