// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace accel::cli {

// A member of a JSON object if it has the expected type, else the fallback:
// replies from a newer or older daemon may lack keys.
template <typename T>
T field(const nlohmann::json& object, const char* key, T fallback) {
    auto it = object.find(key);
    if (it == object.end())
        return fallback;
    if constexpr (std::is_same_v<T, std::string>) {
        return it->is_string() ? it->get<std::string>() : fallback;
    } else if constexpr (std::is_same_v<T, bool>) {
        return it->is_boolean() ? it->get<bool>() : fallback;
    } else {
        return it->is_number() ? it->get<T>() : fallback;
    }
}

} // namespace accel::cli
