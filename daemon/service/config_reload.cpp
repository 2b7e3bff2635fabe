// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/config_reload.h"

#include <tuple>
#include <utility>

namespace accel {

namespace {

// Settings that only a start applies, with their accelcald.conf names:
// the readings socket and its limits are set up once, the bus connection
// and the IIO context are opened once, and the metrics exporter watches its
// directory from the start.
constexpr auto kStartOnlySettings = std::make_tuple(
    std::pair{"uri", &DaemonConfig::uri}, std::pair{"device", &DaemonConfig::device},
    std::pair{"bus", &DaemonConfig::bus}, std::pair{"socket", &DaemonConfig::socketPath},
    std::pair{"calibration", &DaemonConfig::calibrationPath},
    std::pair{"max-clients", &DaemonConfig::maxClients},
    std::pair{"gyroscope", &DaemonConfig::gyroscope},
    std::pair{"queue-limit", &DaemonConfig::queueLimitBytes},
    std::pair{"stall-timeout", &DaemonConfig::stallTimeoutUs},
    std::pair{"metrics-dir", &DaemonConfig::metricsDirectory});

} // namespace

ConfigReload reloadConfig(const DaemonConfig& running, DaemonConfig loaded) {
    ConfigReload reload{std::move(loaded), {}};
    std::apply(
        [&](const auto&... setting) {
            const auto keep = [&](const auto& named) {
                const auto member = named.second;
                if (reload.config.*member != running.*member)
                    reload.deferred.push_back(named.first);
                reload.config.*member = running.*member;
            };
            (keep(setting), ...);
        },
        kStartOnlySettings);
    return reload;
}

} // namespace accel
