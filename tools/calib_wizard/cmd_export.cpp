// SPDX-License-Identifier: LGPL-2.1-or-later
#include <filesystem>

#include "api.h"
#include "bus_client.h"
#include "commands.h"
#include "output.h"

namespace accel::cli {

Outcome<void> exportCommand(const Options& options) {
    // The daemon writes the file, so it needs an absolute path; relative
    // paths are the caller's, resolved here.
    std::error_code ec;
    std::filesystem::path path = std::filesystem::absolute(options.exportPath, ec);
    if (ec)
        return failure(ExitCode::BadInput,
                       "Failed to resolve " + options.exportPath + ": " + ec.message());
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    auto reply = (*bus)->call(api::kWizardInterface, "ExportCapture", [&](sd_bus_message* m) {
        return sd_bus_message_append(m, "s", path.c_str());
    });
    if (!reply)
        return std::unexpected(reply.error());
    printLine("Capture written to " + path.string());
    return {};
}

} // namespace accel::cli
