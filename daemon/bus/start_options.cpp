// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/start_options.h"

#include <cmath>
#include <functional>
#include <optional>
#include <string_view>

#include <fmt/core.h>

#include "base/number_format.h"
#include "base/text_escape.h"
#include "capture/pose_design.h"
#include "fit/gravity.h"

namespace accel {

namespace {

std::optional<int64_t> asInteger(const OptionValue& option) {
    if (const auto* i = std::get_if<int64_t>(&option.value))
        return *i;
    if (const auto* u = std::get_if<uint64_t>(&option.value))
        return *u > uint64_t(INT64_MAX) ? std::nullopt : std::optional<int64_t>(int64_t(*u));
    return std::nullopt;
}

// Doubles, and integers for convenience (busctl users type "seconds u 5").
std::optional<double> asNumber(const OptionValue& option) {
    if (const auto* d = std::get_if<double>(&option.value))
        return *d;
    if (auto i = asInteger(option))
        return double(*i);
    return std::nullopt;
}

std::unexpected<Error> invalid(std::string message) {
    return fail(ErrorKind::InvalidArgs, std::move(message));
}

Result<double> numberInRange(const std::string& name, const OptionValue& option, double min,
                             double max, const char* unit) {
    std::optional<double> value = asNumber(option);
    if (!value)
        return invalid(
            fmt::format("Option '{}' must be a number (d), not '{}'", name, option.signature));
    if (!std::isfinite(*value) || *value < min || *value > max)
        return invalid(fmt::format("Option '{}' must be between {} and {} {}, not {}", name,
                                   formatDouble(min), formatDouble(max), unit,
                                   formatDouble(*value)));
    return *value;
}

// The options that are a number in a range: seconds, g, latitude, altitude.
struct NumberOption {
    std::string_view name;
    double min, max;
    const char* unit;
    std::optional<double>& (*field)(StartRequest& request);
};

constexpr NumberOption kNumberOptions[] = {
    {"seconds", kMinSecondsPerPose, kMaxSecondsPerPose, "seconds",
     [](StartRequest& r) -> std::optional<double>& { return r.secondsPerPose; }},
    {"g", kMinLocalGravity, kMaxLocalGravity, "m/s^2",
     [](StartRequest& r) -> std::optional<double>& { return r.gravity.value; }},
    {"latitude", kMinLatitudeDeg, kMaxLatitudeDeg, "degrees",
     [](StartRequest& r) -> std::optional<double>& { return r.gravity.latitudeDeg; }},
    {"altitude", kMinAltitudeM, kMaxAltitudeM, "metres",
     [](StartRequest& r) -> std::optional<double>& { return r.gravity.altitudeM; }},
};

const NumberOption* findNumberOption(std::string_view name) {
    for (const NumberOption& option : kNumberOptions)
        if (option.name == name)
            return &option;
    return nullptr;
}

} // namespace

Result<StartRequest> parseStartOptions(const OptionMap& options) {
    StartRequest request;
    for (const auto& [name, option] : options) {
        if (name == "poses") {
            std::optional<int64_t> poses = asInteger(option);
            if (!poses)
                return invalid(fmt::format(
                    "Option 'poses' must be an unsigned integer (u), not '{}'", option.signature));
            if (*poses < 0 || *poses > 1000 || !isSupportedPoseCount(unsigned(*poses)))
                return invalid(fmt::format("Option 'poses' must be 9, 12 or 18, not {}", *poses));
            request.poses = unsigned(*poses);
        } else if (const NumberOption* number = findNumberOption(name)) {
            Result<double> v = numberInRange(name, option, number->min, number->max, number->unit);
            if (!v)
                return std::unexpected(v.error());
            number->field(request) = *v;
        } else if (name == "auto") {
            const auto* b = std::get_if<bool>(&option.value);
            if (!b)
                return invalid(
                    fmt::format("Option 'auto' must be a boolean (b), not '{}'", option.signature));
            request.autoCapture = *b;
        } else if (name == "order") {
            const auto* text = std::get_if<std::string>(&option.value);
            if (!text)
                return invalid(
                    fmt::format("Option 'order' must be a string (s), not '{}'", option.signature));
            if (*text != "guided" && *text != "any")
                return invalid(fmt::format("Option 'order' must be 'guided' or 'any', not '{}'",
                                           escapeControl(text->substr(0, 64))));
            request.anyOrder = *text == "any";
        } else {
            return invalid(fmt::format("Unknown option '{}' (known: poses, seconds, g, latitude, "
                                       "altitude, auto, order)",
                                       name));
        }
    }
    const GravitySetting& g = request.gravity;
    if (g.value && (g.latitudeDeg || g.altitudeM))
        return invalid("Option 'g' conflicts with 'latitude'/'altitude': give one or the other");
    if (g.altitudeM && !g.latitudeDeg)
        return invalid("Option 'altitude' needs 'latitude' as well");
    return request;
}

} // namespace accel
