// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/gravity_choice.h"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "base/number_format.h"
#include "base/text_escape.h"

namespace accel::cli {

namespace {

std::string locationText(const GravitySetting& s, const char* latitude, const char* altitude) {
    std::string text = fmt::format("{}{}", latitude, formatDouble(*s.latitudeDeg));
    if (s.altitudeM)
        text += fmt::format("{}{}", altitude, formatDouble(*s.altitudeM));
    return text;
}

double resolvedValue(const GravitySetting& setting) {
    const auto g = setting.resolve();
    return g && *g ? (*g)->value() : kStandardGravity;
}

} // namespace

GravityChoice gravityFromOptions(const GravitySetting& options) {
    GravityChoice choice;
    if (!options.given())
        return choice;
    choice.origin = GravityOrigin::Option;
    choice.request = options;
    choice.value = resolvedValue(options);
    return choice;
}

std::optional<GravityChoice> gravityFromConfig(double configured, const std::string& source) {
    if ((source != "value" && source != "location") || !Gravity::checkValue(configured))
        return std::nullopt;
    GravityChoice choice;
    choice.origin = GravityOrigin::Config;
    choice.value = configured;
    choice.configSource = source;
    return choice;
}

std::expected<std::optional<GravitySetting>, std::string>
parseGravityAnswer(std::string_view text) {
    std::vector<std::string> tokens;
    std::string token;
    for (char c : text.substr(0, 128)) {
        if (c == ' ' || c == '\t' || c == ',') {
            if (!token.empty())
                tokens.push_back(std::move(token));
            token.clear();
        } else if (c != '\r' && c != '\n') {
            token += c;
        }
    }
    if (!token.empty())
        tokens.push_back(std::move(token));
    if (tokens.empty())
        return std::nullopt;

    const std::string accepted =
        fmt::format("enter a g from {} to {} m/s^2, a latitude from {} to {} degrees with an "
                    "optional altitude in metres, or nothing for the standard {}",
                    formatDouble(kMinLocalGravity), formatDouble(kMaxLocalGravity),
                    formatDouble(kMinLatitudeDeg), formatDouble(kMaxLatitudeDeg),
                    formatDouble(kStandardGravity));
    std::vector<double> numbers;
    for (const std::string& t : tokens) {
        auto number = parseDouble(t);
        if (!number || tokens.size() > 2)
            return std::unexpected(fmt::format("'{}' is not understood: {}",
                                               escapeControl(text.substr(0, 40)), accepted));
        numbers.push_back(*number);
    }
    GravitySetting setting;
    if (numbers.size() == 1 && numbers[0] >= kMinLocalGravity && numbers[0] <= kMaxLocalGravity) {
        setting.value = numbers[0];
        return setting;
    }
    setting.latitudeDeg = numbers[0];
    if (numbers.size() == 2)
        setting.altitudeM = numbers[1];
    if (auto ok = setting.resolve(); !ok)
        return std::unexpected(fmt::format("{}: {}", ok.error().message, accepted));
    return setting;
}

std::string gravityQuestion() {
    return fmt::format("Local gravity is not set (--g, --latitude, or accelcald.conf). Enter g in "
                       "m/s^2 ({} to {}), or your latitude in degrees and, optionally, altitude in "
                       "metres (e.g. 48.1 520), or press Enter for the standard {}: ",
                       formatDouble(kMinLocalGravity), formatDouble(kMaxLocalGravity),
                       formatDouble(kStandardGravity));
}

std::string describeGravity(const GravityChoice& c) {
    const std::string g = fmt::format("Gravity: {:.5f} m/s^2", c.value);
    switch (c.origin) {
    case GravityOrigin::Option:
        if (c.request.value)
            return g + ", from --g.";
        return fmt::format("{}, from {} (WGS-84 normal gravity).", g,
                           locationText(c.request, "--latitude ", " --altitude "));
    case GravityOrigin::Config:
        return fmt::format("{}, from accelcald's configuration ({}).", g,
                           c.configSource == "value" ? "gravity" : "latitude/altitude");
    case GravityOrigin::Answer:
        if (c.request.value)
            return g + ", as entered.";
        return fmt::format("{}, from {} as entered (WGS-84 normal gravity).", g,
                           locationText(c.request, "latitude ", ", altitude ") +
                               (c.request.altitudeM ? " m" : ""));
    case GravityOrigin::Standard:
        break;
    }
    return fmt::format("{}, the standard value: none is set with --g, --latitude or in "
                       "accelcald.conf{}. Local g differs from it by up to 0.3 % (about 3 mg), "
                       "which this calibration will carry; give --latitude or --g for a better "
                       "one.",
                       g, c.whyNotAsked.empty() ? "" : ", and " + c.whyNotAsked);
}

} // namespace accel::cli
