// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <string>

#include <fmt/format.h>

#include "clients/bus_client.h"

/*
 * a{sv} dictionaries carry the wizard's options and its fit results.  JSON is
 * the natural in-memory form here: it is what --json prints, and the summary
 * reads the same object whether it came from the bus or from an offline fit.
 */
namespace accel::cli {

namespace {

int appendVariant(sd_bus_message* m, const nlohmann::json& value) {
    switch (value.type()) {
    case nlohmann::json::value_t::boolean:
        return sd_bus_message_append(m, "v", "b", value.get<bool>() ? 1 : 0);
    case nlohmann::json::value_t::number_unsigned:
        return sd_bus_message_append(m, "v", "u", value.get<uint32_t>());
    case nlohmann::json::value_t::number_integer:
        return sd_bus_message_append(m, "v", "i", value.get<int32_t>());
    case nlohmann::json::value_t::number_float:
        return sd_bus_message_append(m, "v", "d", value.get<double>());
    case nlohmann::json::value_t::string:
        return sd_bus_message_append(m, "v", "s", value.get_ref<const std::string&>().c_str());
    default:
        return -EINVAL;
    }
}

template <typename T>
int readBasic(sd_bus_message* m, const char* type, nlohmann::json& out) {
    T value{};
    int r = sd_bus_message_read(m, type, &value);
    out = value;
    return r;
}

Outcome<nlohmann::json> readVariant(sd_bus_message* m) {
    const char* contents = nullptr;
    char type = 0;
    if (sd_bus_message_peek_type(m, &type, &contents) < 0 || type != 'v' || !contents)
        return failure(ExitCode::Failed, "Failed to parse a reply: expected a variant");
    if (sd_bus_message_enter_container(m, 'v', contents) < 0)
        return failure(ExitCode::Failed, "Failed to parse a reply: bad variant");

    std::string signature = contents;
    nlohmann::json value;
    int r = 0;
    if (signature == "d") {
        r = readBasic<double>(m, "d", value);
    } else if (signature == "u") {
        r = readBasic<uint32_t>(m, "u", value);
    } else if (signature == "t") {
        r = readBasic<uint64_t>(m, "t", value);
    } else if (signature == "i") {
        r = readBasic<int32_t>(m, "i", value);
    } else if (signature == "x") {
        r = readBasic<int64_t>(m, "x", value);
    } else if (signature == "b") {
        int b = 0;
        r = sd_bus_message_read(m, "b", &b);
        value = b != 0;
    } else if (signature == "s") {
        const char* s = nullptr;
        r = sd_bus_message_read(m, "s", &s);
        value = s ? s : "";
    } else if (signature == "ad") {
        const void* data = nullptr;
        size_t size = 0;
        r = sd_bus_message_read_array(m, 'd', &data, &size);
        value = nlohmann::json::array();
        for (size_t i = 0; r >= 0 && i < size / sizeof(double); i++)
            value.push_back(static_cast<const double*>(data)[i]);
    } else if (signature == "as") {
        value = nlohmann::json::array();
        r = sd_bus_message_enter_container(m, 'a', "s");
        const char* s = nullptr;
        while (r >= 0 && (r = sd_bus_message_read(m, "s", &s)) > 0)
            value.push_back(s);
        if (r >= 0)
            r = sd_bus_message_exit_container(m);
    } else if (signature == "a{sd}") {
        // Named figures (a history entry's metrics).
        value = nlohmann::json::object();
        r = sd_bus_message_enter_container(m, 'a', "{sd}");
        const char* key = nullptr;
        double number = 0;
        while (r >= 0 && (r = sd_bus_message_read(m, "{sd}", &key, &number)) > 0)
            value[key ? key : ""] = number;
        if (r >= 0)
            r = sd_bus_message_exit_container(m);
    } else {
        // Unknown types are skipped, not fatal: a newer daemon may add keys.
        r = sd_bus_message_skip(m, signature.c_str());
        value = nullptr;
    }
    if (r < 0 || sd_bus_message_exit_container(m) < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to parse a reply value of type {}", signature));
    return value;
}

} // namespace

int appendVardict(sd_bus_message* m, const nlohmann::json& object) {
    int r = sd_bus_message_open_container(m, 'a', "{sv}");
    for (auto it = object.begin(); r >= 0 && it != object.end(); ++it) {
        r = sd_bus_message_open_container(m, 'e', "sv");
        if (r >= 0)
            r = sd_bus_message_append(m, "s", it.key().c_str());
        if (r >= 0)
            r = appendVariant(m, it.value());
        if (r >= 0)
            r = sd_bus_message_close_container(m);
    }
    if (r >= 0)
        r = sd_bus_message_close_container(m);
    return r;
}

Outcome<nlohmann::json> readVardict(sd_bus_message* m) {
    if (sd_bus_message_enter_container(m, 'a', "{sv}") < 0)
        return failure(ExitCode::Failed, "Failed to parse a reply: expected a{sv}");
    nlohmann::json object = nlohmann::json::object();
    for (;;) {
        int r = sd_bus_message_enter_container(m, 'e', "sv");
        if (r < 0)
            return failure(ExitCode::Failed, "Failed to parse a reply entry");
        if (r == 0)
            break;
        const char* key = nullptr;
        if (sd_bus_message_read(m, "s", &key) < 0)
            return failure(ExitCode::Failed, "Failed to parse a reply key");
        auto value = readVariant(m);
        if (!value)
            return std::unexpected(value.error());
        if (!value->is_null())
            object[key] = std::move(*value);
        if (sd_bus_message_exit_container(m) < 0)
            return failure(ExitCode::Failed, "Failed to parse a reply entry");
    }
    if (sd_bus_message_exit_container(m) < 0)
        return failure(ExitCode::Failed, "Failed to parse a reply: bad a{sv}");
    return object;
}

} // namespace accel::cli
