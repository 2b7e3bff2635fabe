// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <accelcal/client.h>
#include <nlohmann/json.hpp>

#include "clients/exit_code.h"

namespace accel::cli {

// One line of the socket that is a JSON object.
struct ReadingsMessage {
    std::string line; // as it came, without its newline
    nlohmann::json json;
    std::string kind; // its "class" (HELLO, ACCEL, ...); empty if it has none
};

// What calib-wizard asks of the stream (the watch command libaccelcal sends).
struct ReadingsSettings {
    std::optional<double> rateHz; // readings per second; none: every reading
    bool raw = false;             // uncorrected V as well (raw_x, raw_y, raw_z)
    bool temperature = false;     // the die temperature (temp_c)
    // The gyro uncorrected (graw_x, graw_y, graw_z; protocol minor 4).
    bool gyroRaw = false;
};

/*
 * accelcald's readings socket through libaccelcal (docs/socket-protocol.md),
 * message by message as the daemon sent them: `watch --json` prints them as
 * they come, `check` and `thermal` read their members.  The library refuses
 * a peer that is not accelcald and a protocol it does not know; the
 * connection is not remade (reconnection off): an end of the stream is an
 * end of the command.
 */
class ReadingsClient {
public:
    static Outcome<ReadingsClient> connect(const std::string& path,
                                           const ReadingsSettings& settings = {});

    // The next line that is a JSON object, with its class, blocking, for a
    // loop that Ctrl-C ends: nullopt once `interrupted` says so (the caller's
    // signal flag, views/terminal.h), before or during the read.  The end of
    // the stream is an error, with `closedNote` after what it says.
    using InterruptedCheck = bool (*)();
    Outcome<std::optional<ReadingsMessage>> readMessage(InterruptedCheck interrupted,
                                                        const std::string& closedNote = "");

private:
    struct Free {
        void operator()(accelcal_client* client) const { accelcal_client_free(client); }
    };
    ReadingsClient(accelcal_client* client, std::string path);

    std::unique_ptr<accelcal_client, Free> client_;
    std::string path_;
    // What the library's message callback handed over, oldest first; on the
    // heap, so that a moved client keeps the callback's target.
    std::unique_ptr<std::deque<std::string>> lines_;
};

} // namespace accel::cli
