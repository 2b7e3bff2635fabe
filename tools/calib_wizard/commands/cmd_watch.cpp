// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "api.h"
#include "clients/bus_client.h"
#include "clients/readings_client.h"
#include "commands/commands.h"
#include "views/output.h"
#include "views/terminal.h"

namespace accel::cli {

namespace {

Outcome<std::string> socketPath(const Options& options) {
    if (options.watch.socketPath)
        return *options.watch.socketPath;
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    return (*bus)->stringProperty(api::kSensorInterface, "ReadingsSocket");
}

std::string describeHello(const nlohmann::json& hello) {
    std::string calibration = field<bool>(hello, "calibrated", false)
                                  ? "calibrated"
                                  : "NOT calibrated (raw values; run 'calib-wizard run')";
    return fmt::format("# {} at {:.1f} Hz, {}, {}", field<std::string>(hello, "device", "?"),
                       field<double>(hello, "rate_hz", 0), field<std::string>(hello, "units", "?"),
                       calibration);
}

std::string describeAccel(const nlohmann::json& accel, bool raw) {
    double x = field<double>(accel, "x", NAN), y = field<double>(accel, "y", NAN),
           z = field<double>(accel, "z", NAN);
    std::string line =
        fmt::format("{:>8} {:>+10.5f} {:>+10.5f} {:>+10.5f}  |a| {:.5f}",
                    field<uint64_t>(accel, "seq", 0), x, y, z, std::sqrt(x * x + y * y + z * z));
    if (raw && accel.contains("raw_x"))
        line += fmt::format("   raw {:+.5f} {:+.5f} {:+.5f}", field<double>(accel, "raw_x", NAN),
                            field<double>(accel, "raw_y", NAN), field<double>(accel, "raw_z", NAN));
    return line;
}

} // namespace

Outcome<void> watchCommand(const Options& options) {
    auto path = socketPath(options);
    if (!path)
        return std::unexpected(path.error());
    auto client =
        ReadingsClient::connect(*path, {.rateHz = options.watch.rateHz, .raw = options.watch.raw});
    if (!client)
        return std::unexpected(client.error());
    installInterruptHandler();

    unsigned shown = 0;
    bool headerShown = false;
    // Running mean and spread of |a|: calibrated, it is local g at rest.
    double sum = 0, sumSquares = 0;
    while (options.watch.count == 0 || shown < options.watch.count) {
        auto read = client->readMessage(interrupted);
        if (!read)
            return std::unexpected(read.error());
        if (!*read)
            return {};
        const std::string& line = (*read)->line;
        const nlohmann::json& message = (*read)->json;
        const std::string& kind = (*read)->kind;
        if (options.json) {
            printLine(line);
            if (kind == "ACCEL")
                shown++;
            continue;
        }
        if (kind == "HELLO") {
            printLine(describeHello(message));
        } else if (kind == "ACCEL") {
            if (!headerShown) {
                printLine(fmt::format("{:>8} {:>10} {:>10} {:>10}  (m/s^2)", "seq", "x", "y", "z"));
                headerShown = true;
            }
            printLine(describeAccel(message, options.watch.raw));
            double x = field<double>(message, "x", 0), y = field<double>(message, "y", 0),
                   z = field<double>(message, "z", 0);
            double norm = std::sqrt(x * x + y * y + z * z);
            sum += norm;
            sumSquares += norm * norm;
            shown++;
        } else if (kind == "DROPPED") {
            printLine(fmt::format("# {} readings dropped: this terminal is too slow",
                                  field<uint64_t>(message, "count", 0)));
        } else if (kind == "CALIBRATION") {
            printLine("# calibration changed: " + line);
        } else if (kind == "ERROR") {
            printLine("# error from accelcald: " + field<std::string>(message, "message", line));
        }
    }
    if (!options.json && shown > 1) {
        double mean = sum / shown;
        double spread = std::sqrt(std::max(0.0, sumSquares / shown - mean * mean));
        printLine(fmt::format("# {} readings: mean |a| {:.5f} m/s^2, standard deviation {:.5f}",
                              shown, mean, spread));
    }
    return {};
}

} // namespace accel::cli
