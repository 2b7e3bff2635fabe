// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <string>
#include <string_view>
#include <utility>

#include "base/enum_names.h"

namespace accel {

/*
 * What kind of failure an Error is, in the domain's words.  This is the one
 * vocabulary the daemon speaks: daemon/bus/bus_error.cpp maps it onto the
 * D-Bus error names of api.h (one table), and calib-wizard maps those names
 * onto its exit codes (one table: exitCodeForBusError(), bus_client.cpp).
 * An errno is not a kind: it stays in Error::code where an OS call failed.
 */
enum class ErrorKind {
    Failed,        // anything else; `code` says which OS call failed, if one did
    InvalidArgs,   // the request itself is wrong (an option, a pose number, a path)
    InvalidState,  // not now: the session is not in a state that allows it
    Busy,          // someone else holds it: a session, a save, an authorization
    Rejected,      // understood and refused on its merits (a pose captured twice)
    NoDevice,      // the sensor is absent or not streaming
    NotAuthorized, // the caller may not do this
    StoreFailed,   // the calibration store could not be written
};

inline constexpr EnumName<ErrorKind> kErrorKindNames[] = {
    {ErrorKind::Failed, "failed"},
    {ErrorKind::InvalidArgs, "invalid-args"},
    {ErrorKind::InvalidState, "invalid-state"},
    {ErrorKind::Busy, "busy"},
    {ErrorKind::Rejected, "rejected"},
    {ErrorKind::NoDevice, "no-device"},
    {ErrorKind::NotAuthorized, "not-authorized"},
    {ErrorKind::StoreFailed, "store-failed"},
};

// "failed", "invalid-args", ... (for logs and tests).
constexpr std::string_view errorKindName(ErrorKind kind) {
    return enumName(kErrorKindNames, kind);
}

/*
 * An error as the rest of the system understands it: its kind, the negative
 * errno of the OS call that failed (0 when none did), and a sentence for
 * people.  Messages read "Failed to X: why" or name the offending input.
 */
struct Error {
    int code = 0; // negative errno, e.g. -ENOENT, when an OS call failed
    std::string message;
    ErrorKind kind = ErrorKind::Failed; // last, so that Error{code, message} stays an OS error
};

template <typename T>
using Result = std::expected<T, Error>;

// A failed OS call (or a parser that reports -EINVAL/-EBADMSG as before).
inline std::unexpected<Error> fail(int code, std::string message) {
    return std::unexpected<Error>(Error{code, std::move(message), ErrorKind::Failed});
}

// A domain failure: no errno behind it.
inline std::unexpected<Error> fail(ErrorKind kind, std::string message) {
    return std::unexpected<Error>(Error{0, std::move(message), kind});
}

// Prefix an error's message with context, keeping its kind and code.
inline std::unexpected<Error> fail(const Error& inner, std::string_view context) {
    return std::unexpected<Error>(
        Error{inner.code, std::string(context) + ": " + inner.message, inner.kind});
}

} // namespace accel
