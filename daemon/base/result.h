// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <string>
#include <utility>

namespace accel {

/*
 * An error as the rest of the system understands it: a negative errno, for
 * callers that map it onto D-Bus or exit codes, and a sentence for people.
 * Messages read "Failed to X: why" or name the offending input.
 */
struct Error {
    int code = 0; // negative errno, e.g. -EINVAL
    std::string message;
};

template <typename T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> fail(int code, std::string message) {
    return std::unexpected<Error>(Error{code, std::move(message)});
}

// Prefix an error's message with context, keeping its code.
inline std::unexpected<Error> fail(const Error& inner, std::string_view context) {
    return std::unexpected<Error>(Error{inner.code, std::string(context) + ": " + inner.message});
}

} // namespace accel
