// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cerrno>
#include <exception>

#include "base/log.h"

namespace accel {

/*
 * Runs `body` on behalf of a C callback (an sd-event source, an sd-bus
 * vtable handler, property getter, reply or track handler): libsystemd is C,
 * so no exception may leave, of any type — one escaping would terminate the
 * daemon.  An escaping exception is a bug; it is logged and turned into
 * -EIO, which the caller's return value carries to libsystemd.
 */
template <typename Body>
int guardCallback(const char* what, Body&& body) noexcept {
    try {
        return body();
    } catch (const std::exception& e) {
        log::error("Failed to handle {}: unexpected exception: {}", what, e.what());
    } catch (...) {
        log::error("Failed to handle {}: unexpected exception", what);
    }
    return -EIO;
}

} // namespace accel
