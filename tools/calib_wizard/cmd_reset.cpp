// SPDX-License-Identifier: LGPL-2.1-or-later
#include "api.h"
#include "bus_client.h"
#include "commands.h"
#include "output.h"

namespace accel::cli {

Outcome<void> resetCommand(const Options& options) {
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    auto reply = (*bus)->call(api::kSensorInterface, "Reset");
    if (!reply)
        return std::unexpected(reply.error());
    printLine("Calibration removed: readings are now uncalibrated (counts x scale).");
    return {};
}

} // namespace accel::cli
