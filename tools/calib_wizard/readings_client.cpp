// SPDX-License-Identifier: LGPL-2.1-or-later
#include "readings_client.h"

#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "output.h"
#include "terminal.h"

namespace accel::cli {

Outcome<ReadingsClient> ReadingsClient::connect(const std::string& path) {
    struct sockaddr_un address {};
    if (path.empty() || path.size() >= sizeof(address.sun_path))
        return failure(ExitCode::Usage, fmt::format("Invalid socket path '{}'", path));
    int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to create a socket: {}", std::strerror(errno)));
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.data(), path.size());
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) < 0) {
        int e = errno;
        ::close(fd);
        if (e == EACCES || e == EPERM)
            return failure(ExitCode::NotAuthorized,
                           fmt::format("Failed to connect to {}: {}. Readings are for the "
                                       "'accelcal' group: add yourself with 'sudo adduser $USER "
                                       "accelcal' and log in again.",
                                       path, std::strerror(e)));
        return failure(ExitCode::Unreachable,
                       fmt::format("Failed to connect to {}: {}. Is accelcald running "
                                   "('systemctl status accelcald')?",
                                   path, std::strerror(e)));
    }
    return ReadingsClient(fd);
}

Outcome<void> ReadingsClient::send(const nlohmann::json& command) {
    std::string line = command.dump() + "\n";
    size_t done = 0;
    while (done < line.size()) {
        ssize_t n = ::send(fd_.get(), line.data() + done, line.size() - done, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return failure(
                ExitCode::Failed,
                fmt::format("Failed to send to the readings socket: {}", std::strerror(errno)));
        done += static_cast<size_t>(n);
    }
    return {};
}

Outcome<std::optional<std::string>> ReadingsClient::readLine() {
    for (;;) {
        size_t newline = buffer_.find('\n');
        if (newline != std::string::npos) {
            std::string line = buffer_.substr(0, newline);
            buffer_.erase(0, newline + 1);
            return line;
        }
        char chunk[4096];
        ssize_t n = ::read(fd_.get(), chunk, sizeof(chunk));
        if (n < 0 && errno == EINTR)
            return failure(ExitCode::Cancelled, "Interrupted");
        if (n < 0)
            return failure(ExitCode::Failed, fmt::format("Failed to read the readings socket: {}",
                                                         std::strerror(errno)));
        if (n == 0)
            return std::optional<std::string>();
        buffer_.append(chunk, static_cast<size_t>(n));
    }
}

Outcome<std::optional<ReadingsMessage>> ReadingsClient::readMessage(const std::string& closedNote) {
    for (;;) {
        if (interrupted())
            return std::nullopt;
        auto line = readLine();
        if (!line) {
            if (interrupted())
                return std::nullopt;
            return std::unexpected(line.error());
        }
        if (!*line)
            return failure(ExitCode::Unreachable,
                           "accelcald closed the readings socket" +
                               (closedNote.empty() ? std::string() : "; " + closedNote));
        nlohmann::json json = nlohmann::json::parse(**line, nullptr, false);
        if (json.is_object()) {
            std::string kind = field<std::string>(json, "class", "");
            return ReadingsMessage{std::move(**line), std::move(json), std::move(kind)};
        }
    }
}

} // namespace accel::cli
