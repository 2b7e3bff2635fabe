// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <optional>
#include <string>
#include <string_view>

#include "fit/gravity.h"

namespace accel::cli {

// Where the g of a run comes from, in the order they are looked at.
enum class GravityOrigin { Option, Config, Answer, Standard };

/*
 * The g a run uses, decided before the first pose so that the person sees
 * it then and not as a warning after the last one.  `request` is what Start
 * is given: empty when the daemon's configuration (or the standard value)
 * applies.
 */
struct GravityChoice {
    GravityOrigin origin = GravityOrigin::Standard;
    GravitySetting request;
    double value = kStandardGravity; // m/s^2, as the fit will use it
    std::string configSource;        // Config: the daemon's GravitySource ("value", "location")
    std::string whyNotAsked;         // Standard: "--yes asks nothing", "nobody to ask"
};

// The setting given on the command line, resolved (checked by the parser).
GravityChoice gravityFromOptions(const GravitySetting& options);

// The daemon's ConfiguredGravity and GravitySource; nullopt when none is set.
std::optional<GravityChoice> gravityFromConfig(double configured, const std::string& source);

/*
 * One answer to the question: a g from 9.7 to 9.9 m/s^2, or a latitude in
 * degrees with an optional altitude in metres ("48.1 520"); a latitude
 * between 9.7 and 9.9 degrees needs its altitude.  Empty: the standard
 * value (nullopt).  Errors are a sentence saying what is accepted.
 */
std::expected<std::optional<GravitySetting>, std::string> parseGravityAnswer(std::string_view text);

// The question asked when no g is set anywhere.
std::string gravityQuestion();

// "Gravity: 9.80589 m/s^2, from --latitude 45 --altitude 100."; the
// standard value with why it is used and what it costs.
std::string describeGravity(const GravityChoice& choice);

} // namespace accel::cli
