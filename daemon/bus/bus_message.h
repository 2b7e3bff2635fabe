// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>
#include <string>

#include <systemd/sd-bus.h>

#include "base/result.h"
#include "bus/start_options.h"

namespace accel {

/*
 * Bounds on an a{sv} options dictionary, checked while it is read, so that
 * a hostile caller's million keys cost a few dozen entries' work and no
 * memory: the known options are six.
 */
inline constexpr size_t kMaxOptions = 32;
inline constexpr size_t kMaxOptionKeyBytes = 64;
inline constexpr size_t kMaxOptionStringBytes = 256;

/*
 * Reads an a{sv} argument into an OptionMap.  Values of basic types are
 * decoded; containers are skipped and kept with only their signature, so
 * that validation can refuse them by name rather than fail the whole call.
 * Fails (InvalidArgs) at the first entry past kMaxOptions, a key or string
 * longer than its bound, or a key given twice, before reading further.
 */
Result<OptionMap> readOptionMap(sd_bus_message* message);

// Appends one a{sv} entry.
int appendDictDouble(sd_bus_message* message, const char* key, double value);
int appendDictUint(sd_bus_message* message, const char* key, uint32_t value);
int appendDictBool(sd_bus_message* message, const char* key, bool value);
int appendDictString(sd_bus_message* message, const char* key, const std::string& value);
int appendDictDoubles(sd_bus_message* message, const char* key, std::span<const double> values);

// Appends an array of `contents` ("s", "(td)"): each of `items` by
// `append(message, item)`, which returns what sd_bus_message_append would.
template <typename Items, typename Append>
int appendArray(sd_bus_message* message, const char* contents, const Items& items, Append append) {
    int r = sd_bus_message_open_container(message, SD_BUS_TYPE_ARRAY, contents);
    if (r < 0)
        return r;
    for (const auto& item : items)
        if ((r = append(message, item)) < 0)
            return r;
    return sd_bus_message_close_container(message);
}

} // namespace accel
