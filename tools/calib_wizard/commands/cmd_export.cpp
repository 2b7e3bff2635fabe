// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include "api.h"
#include "clients/bus_client.h"
#include "commands/commands.h"
#include "views/output.h"

namespace accel::cli {

Outcome<void> exportCaptureTo(BusClient& bus, const std::string& path) {
    // Opened here, with the user's rights, and handed over: the daemon never
    // opens a path, and the file is where the user sees it.  A new file, so
    // that an export never replaces one.
    int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
        return failure(ExitCode::BadInput,
                       fmt::format("Failed to create {}: {}", path, std::strerror(errno)));
    auto reply = bus.call(api::kWizardInterface, "ExportCapture",
                          [&](sd_bus_message* m) { return sd_bus_message_append(m, "h", fd); });
    ::close(fd);
    if (!reply) {
        ::unlink(path.c_str());
        return std::unexpected(reply.error());
    }
    return {};
}

Outcome<void> exportCommand(const Options& options) {
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    if (auto exported = exportCaptureTo(**bus, options.exportPath); !exported)
        return exported;
    printLine("Capture written to " + options.exportPath);
    return {};
}

} // namespace accel::cli
