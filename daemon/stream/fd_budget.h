// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>

namespace accel::stream {

/*
 * File descriptors are the one resource idle clients can exhaust: each
 * connection holds one, and a daemon out of them cannot sd_notify()
 * (WATCHDOG=1 needs a socket; systemd then kills it), write its store
 * (temp file + directory) or reload its configuration.  So the server
 * keeps a reserve that clients never get, and at start raises the soft
 * RLIMIT_NOFILE, within the hard one, to what max-clients needs.
 */

// Descriptors kept free for everything but clients: sd_notify's socket,
// the store's temp file and directory, the config file on SIGHUP, a
// sensor reopen (libiio context, buffer, epoll, timers: about ten) and a
// margin for libraries.
inline constexpr size_t kFdReserve = 32;
// Descriptors the daemon holds besides clients (stdio, bus, loop, sensor,
// listen socket, signalfds, the writer's eventfd), with headroom.
inline constexpr size_t kFdBaseline = 64;

// Open descriptors of this process (/proc/self/fd), or 0 if unknown.
size_t openFdCount();

// The soft RLIMIT_NOFILE (a huge value when unlimited).
uint64_t fdSoftLimit();

// Raises the soft limit to min(`wanted`, hard) when it is lower; returns
// the soft limit in effect afterwards.  Never lowers it.
uint64_t raiseFdSoftLimit(uint64_t wanted);

} // namespace accel::stream
