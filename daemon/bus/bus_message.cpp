// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/bus_message.h"

#include <cstring>

#include <fmt/core.h>

namespace accel {

namespace {

std::unexpected<Error> readFailure(int r) {
    return std::unexpected(Error{r, fmt::format("Failed to read the options: {}", strerror(-r)),
                                 ErrorKind::InvalidArgs});
}

// One basic value of the wire type, held as the OptionValue's alternative
// (every integer widens to int64_t or uint64_t by its signedness).
template <typename Wire, typename Held>
int readAs(sd_bus_message* message, char type, OptionValue& out) {
    Wire v{};
    int r = sd_bus_message_read_basic(message, type, &v);
    out.value = static_cast<Held>(v);
    return r;
}

// Reads the variant's value, positioned inside the variant.
int readBasic(sd_bus_message* message, char type, OptionValue& out) {
    switch (type) {
    case SD_BUS_TYPE_BOOLEAN:
        return readAs<int, bool>(message, type, out);
    case SD_BUS_TYPE_BYTE:
        return readAs<uint8_t, uint64_t>(message, type, out);
    case SD_BUS_TYPE_INT16:
        return readAs<int16_t, int64_t>(message, type, out);
    case SD_BUS_TYPE_UINT16:
        return readAs<uint16_t, uint64_t>(message, type, out);
    case SD_BUS_TYPE_INT32:
        return readAs<int32_t, int64_t>(message, type, out);
    case SD_BUS_TYPE_UINT32:
        return readAs<uint32_t, uint64_t>(message, type, out);
    case SD_BUS_TYPE_INT64:
        return readAs<int64_t, int64_t>(message, type, out);
    case SD_BUS_TYPE_UINT64:
        return readAs<uint64_t, uint64_t>(message, type, out);
    case SD_BUS_TYPE_DOUBLE:
        return readAs<double, double>(message, type, out);
    case SD_BUS_TYPE_STRING:
    case SD_BUS_TYPE_OBJECT_PATH:
    case SD_BUS_TYPE_SIGNATURE: {
        const char* v = nullptr;
        int r = sd_bus_message_read_basic(message, type, &v);
        // One byte past the bound is enough to refuse it; no more is copied.
        out.value = std::string(v ? v : "", v ? strnlen(v, kMaxOptionStringBytes + 1) : 0);
        return r;
    }
    default:
        return sd_bus_message_skip(message, out.signature.c_str());
    }
}

} // namespace

Result<OptionMap> readOptionMap(sd_bus_message* message) {
    OptionMap options;
    int r = sd_bus_message_enter_container(message, SD_BUS_TYPE_ARRAY, "{sv}");
    if (r < 0)
        return readFailure(r);
    for (;;) {
        r = sd_bus_message_enter_container(message, SD_BUS_TYPE_DICT_ENTRY, "sv");
        if (r < 0)
            return readFailure(r);
        if (r == 0)
            break;
        if (options.size() == kMaxOptions)
            return fail(ErrorKind::InvalidArgs,
                        fmt::format("Too many options: at most {}", kMaxOptions));
        const char* key = nullptr;
        r = sd_bus_message_read_basic(message, SD_BUS_TYPE_STRING, &key);
        if (r < 0)
            return readFailure(r);
        if (strnlen(key, kMaxOptionKeyBytes + 1) > kMaxOptionKeyBytes)
            return fail(ErrorKind::InvalidArgs,
                        fmt::format("Option names are at most {} bytes", kMaxOptionKeyBytes));
        const char* contents = nullptr;
        r = sd_bus_message_peek_type(message, nullptr, &contents);
        if (r < 0)
            return readFailure(r);
        OptionValue value;
        value.signature = contents ? contents : "";
        r = sd_bus_message_enter_container(message, SD_BUS_TYPE_VARIANT, contents);
        if (r < 0)
            return readFailure(r);
        r = readBasic(message, value.signature.size() == 1 ? value.signature[0] : '\0', value);
        if (r < 0)
            return readFailure(r);
        if ((r = sd_bus_message_exit_container(message)) < 0 ||
            (r = sd_bus_message_exit_container(message)) < 0)
            return readFailure(r);
        if (const auto* text = std::get_if<std::string>(&value.value);
            text && text->size() > kMaxOptionStringBytes)
            return fail(ErrorKind::InvalidArgs, fmt::format("Option '{}' is longer than {} bytes",
                                                            key, kMaxOptionStringBytes));
        if (!options.emplace(key, std::move(value)).second)
            return fail(ErrorKind::InvalidArgs, fmt::format("Option '{}' is given twice", key));
    }
    r = sd_bus_message_exit_container(message);
    if (r < 0)
        return readFailure(r);
    return options;
}

int appendDictDouble(sd_bus_message* message, const char* key, double value) {
    return sd_bus_message_append(message, "{sv}", key, "d", value);
}

int appendDictUint(sd_bus_message* message, const char* key, uint32_t value) {
    return sd_bus_message_append(message, "{sv}", key, "u", value);
}

int appendDictBool(sd_bus_message* message, const char* key, bool value) {
    return sd_bus_message_append(message, "{sv}", key, "b", int(value));
}

int appendDictString(sd_bus_message* message, const char* key, const std::string& value) {
    return sd_bus_message_append(message, "{sv}", key, "s", value.c_str());
}

int appendDictDoubles(sd_bus_message* message, const char* key, std::span<const double> values) {
    int r = sd_bus_message_open_container(message, SD_BUS_TYPE_DICT_ENTRY, "sv");
    if (r >= 0)
        r = sd_bus_message_append_basic(message, SD_BUS_TYPE_STRING, key);
    if (r >= 0)
        r = sd_bus_message_open_container(message, SD_BUS_TYPE_VARIANT, "ad");
    if (r >= 0)
        r = sd_bus_message_append_array(message, SD_BUS_TYPE_DOUBLE, values.data(),
                                        values.size() * sizeof(double));
    if (r >= 0)
        r = sd_bus_message_close_container(message);
    if (r >= 0)
        r = sd_bus_message_close_container(message);
    return r;
}

} // namespace accel
