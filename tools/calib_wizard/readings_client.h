// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "exit_code.h"

namespace accel::cli {

/*
 * A client of accelcald's readings socket (docs/socket-protocol.md):
 * newline-delimited JSON, a HELLO line first, then ACCEL lines.
 */
class ReadingsClient {
public:
    static Outcome<ReadingsClient> connect(const std::string& path);
    ReadingsClient(ReadingsClient&& other) noexcept;
    ReadingsClient& operator=(ReadingsClient&&) = delete;
    ~ReadingsClient();

    // Sends one command line, e.g. {"cmd": "watch", "rate_hz": 10}.
    Outcome<void> send(const nlohmann::json& command);

    // The next line (without its newline), blocking; nullopt at end of stream.
    Outcome<std::optional<std::string>> readLine();

private:
    explicit ReadingsClient(int fd) : fd_(fd) {}
    int fd_ = -1;
    std::string buffer_;
};

} // namespace accel::cli
