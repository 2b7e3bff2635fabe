// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "base/unique_fd.h"
#include "exit_code.h"

namespace accel::cli {

// One line of the socket that is a JSON object.
struct ReadingsMessage {
    std::string line; // as it came, without its newline
    nlohmann::json json;
    std::string kind; // its "class" (HELLO, ACCEL, ...); empty if it has none
};

/*
 * A client of accelcald's readings socket (docs/socket-protocol.md):
 * newline-delimited JSON, a HELLO line first, then ACCEL lines.
 */
class ReadingsClient {
public:
    static Outcome<ReadingsClient> connect(const std::string& path);
    ReadingsClient(ReadingsClient&& other) noexcept = default;
    ReadingsClient& operator=(ReadingsClient&&) = delete;

    // Sends one command line, e.g. {"cmd": "watch", "rate_hz": 10}.
    Outcome<void> send(const nlohmann::json& command);

    // The next line (without its newline), blocking; nullopt at end of stream.
    Outcome<std::optional<std::string>> readLine();

    // The next line that is a JSON object (others are skipped: the daemon's
    // protocol tests judge them), with its class, blocking, for a loop that
    // Ctrl-C ends: nullopt once interrupted, before or during the read.  The
    // end of the stream is an error, with `closedNote` after what it says.
    Outcome<std::optional<ReadingsMessage>> readMessage(const std::string& closedNote = "");

private:
    explicit ReadingsClient(int fd) : fd_(fd) {}
    UniqueFd fd_;
    std::string buffer_;
};

} // namespace accel::cli
