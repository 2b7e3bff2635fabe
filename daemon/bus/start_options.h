// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>

#include "base/result.h"
#include "session/start_request.h"

namespace accel {

/*
 * One value of an a{sv} options dictionary, decoded from its variant but
 * still carrying the D-Bus signature it came with, so that validation can
 * name wrong types ("option 'poses' must be an unsigned integer, not 's'").
 */
struct OptionValue {
    std::string signature;
    std::variant<std::monostate, bool, int64_t, uint64_t, double, std::string> value;
};
using OptionMap = std::map<std::string, OptionValue>;

/*
 * Validates Start's options: known keys only, the right types, values in
 * range, no contradictions (g together with latitude/altitude).  Fails with
 * InvalidArgs and a message that names the option.
 */
Result<StartRequest> parseStartOptions(const OptionMap& options);

} // namespace accel
