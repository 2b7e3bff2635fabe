// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string_view>
#include <vector>

#include "store/daemon_config.h"

namespace accel {

/*
 * What a reload (SIGHUP) runs with: the file's settings, except those that
 * need a new socket, bus connection, device connection or exporter, which
 * keep their running values until the next start.  The start-only settings
 * are listed once (config_reload.cpp), so a new setting is reloadable
 * unless it is added there, and nothing is copied by hand.
 */
struct ConfigReload {
    DaemonConfig config;
    // The start-only settings the file changed (their accelcald.conf names),
    // for the log: they take effect at the next start.
    std::vector<std::string_view> deferred;
};

ConfigReload reloadConfig(const DaemonConfig& running, DaemonConfig loaded);

} // namespace accel
