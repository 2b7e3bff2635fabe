// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

#include <systemd/sd-bus.h>

#include "base/guard_callback.h"
#include "base/result.h"

namespace accel {

/*
 * Fills `error` with one of the named errors of daemon/api.h and returns the
 * negative errno that an sd-bus method handler returns with it.
 */
int setBusError(sd_bus_error* error, const char* name, const std::string& message);

// The D-Bus error name of a kind: the one table (bus_error.cpp).
const char* busErrorName(ErrorKind kind);

// Fills `error` with the named error of `cause`'s kind and its message.
int setBusError(sd_bus_error* error, const Error& cause);

// The same for a kind and a message.
int setBusError(sd_bus_error* error, ErrorKind kind, const std::string& message);

/*
 * The C trampoline for a method handler that is a member function:
 * SD_BUS_METHOD(..., &methodTrampoline<Object, &Object::method>, ...) with
 * the object as the vtable's userdata.
 */
template <typename Object, int (Object::*Method)(sd_bus_message*, sd_bus_error*)>
int methodTrampoline(sd_bus_message* call, void* userdata, sd_bus_error* error) noexcept {
    auto* object = static_cast<Object*>(userdata);
    const char* member = sd_bus_message_get_member(call);
    return guardCallback(member ? member : "method call",
                         [&] { return (object->*Method)(call, error); });
}

} // namespace accel
