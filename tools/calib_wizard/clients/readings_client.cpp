// SPDX-License-Identifier: LGPL-2.1-or-later
#include "clients/readings_client.h"

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "clients/json_field.h"

namespace accel::cli {

namespace {

// How long a read waits before looking at Ctrl-C again.
constexpr int kInterruptCheckMs = 200;

void keepLine(const char* json, size_t length, void* lines) {
    static_cast<std::deque<std::string>*>(lines)->emplace_back(json, length);
}

// failure() escapes what the path may carry.
std::unexpected<Failure> connectFailure(const std::string& where, int error) {
    switch (error) {
    case -EACCES:
    case -EPERM:
        return failure(
            ExitCode::NotAuthorized,
            fmt::format("Failed to connect to {}: Permission denied. Readings are for the "
                        "'accelcal' group: add yourself with 'sudo adduser $USER accelcal' "
                        "and log in again.",
                        where));
    case -EPROTO:
    case -EPROTONOSUPPORT:
        return failure(ExitCode::Unreachable,
                       fmt::format("{}: {}", where, accelcal_strerror(error)));
    default:
        return failure(ExitCode::Unreachable,
                       fmt::format("Failed to connect to {}: {}. Is accelcald running ('systemctl "
                                   "status accelcald')?",
                                   where, std::strerror(-error)));
    }
}

} // namespace

ReadingsClient::ReadingsClient(accelcal_client* client, std::string path)
    : client_(client), path_(std::move(path)), lines_(std::make_unique<std::deque<std::string>>()) {
}

Outcome<ReadingsClient> ReadingsClient::connect(const std::string& path,
                                                const ReadingsSettings& settings) {
    if (path.empty())
        return failure(ExitCode::Usage, "Invalid socket path ''");
    accelcal_client* raw = accelcal_client_new(path.c_str());
    if (!raw)
        return failure(ExitCode::Usage,
                       fmt::format("Invalid socket path '{}': {}", path, std::strerror(errno)));
    ReadingsClient client(raw, path);
    accelcal_client* c = client.client_.get();
    accelcal_client_set_reconnect(c, 0);
    accelcal_client_set_message_callback(c, keepLine, client.lines_.get());
    if (settings.rateHz)
        accelcal_client_set_rate(c, *settings.rateHz);
    accelcal_client_set_raw(c, settings.raw);
    accelcal_client_set_temperature(c, settings.temperature);
    if (settings.gyroRaw)
        accelcal_client_set_gyro_raw(c, 1);
    // The library's own bound on HELLO decides; this one only stops a wait
    // that nothing else would.
    const int r = accelcal_client_connect(c, 2 * ACCELCAL_WIRE_HELLO_TIMEOUT_MS);
    if (r < 0)
        return connectFailure(path, r);
    return client;
}

Outcome<std::optional<ReadingsMessage>> ReadingsClient::readMessage(InterruptedCheck interrupted,
                                                                    const std::string& closedNote) {
    for (;;) {
        if (interrupted())
            return std::nullopt;
        while (!lines_->empty()) {
            std::string line = std::move(lines_->front());
            lines_->pop_front();
            nlohmann::json json = nlohmann::json::parse(line, nullptr, false);
            if (json.is_object()) {
                std::string kind = field<std::string>(json, "class", "");
                return ReadingsMessage{std::move(line), std::move(json), std::move(kind)};
            }
        }
        // The readings themselves came to keepLine() as lines.
        struct accelcal_reading reading;
        const int r = accelcal_client_read(client_.get(), &reading, kInterruptCheckMs);
        if (r >= 0 || !lines_->empty())
            continue;
        if (interrupted())
            return std::nullopt;
        if (r == -ECONNRESET)
            return failure(ExitCode::Unreachable,
                           "accelcald closed the readings socket" +
                               (closedNote.empty() ? std::string() : "; " + closedNote));
        return failure(ExitCode::Failed, fmt::format("Failed to read the readings socket {}: {}",
                                                     path_, accelcal_strerror(r)));
    }
}

} // namespace accel::cli
