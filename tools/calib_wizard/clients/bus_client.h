// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <systemd/sd-bus.h>

#include "base/sd_ptr.h"
#include "clients/exit_code.h"

namespace accel::cli {

// The daemon's own owners (base/sd_ptr.h): one set of deleters in the tree.
using BusMessage = SdBusMessagePtr;

/*
 * A small client for accelcald's object on the bus: properties, method calls
 * and signal subscriptions, with D-Bus errors turned into calib-wizard's exit
 * codes and messages that say what to do.  Only names from daemon/api.h are
 * used; the interface itself is conf/io.accelcal.Calibrator1.xml.
 */
// How -H and -M are carried in Options::bus: no D-Bus address starts with '@'.
inline constexpr std::string_view kHostPrefix = "@host:";
inline constexpr std::string_view kMachinePrefix = "@machine:";

// Text from another process, safe to print: control characters and '\\'
// as \xNN, at most 64 bytes of it.
std::string escapeForTerminal(std::string_view text);

// "the system bus", "the system bus of pi@board", "the bus at unix:path=...".
std::string describeBus(const std::string& bus);

class BusClient {
public:
    // bus: "system", "session", a D-Bus address such as "unix:path=/tmp/bus",
    // or kHostPrefix/kMachinePrefix and a host or container name.
    static Outcome<std::unique_ptr<BusClient>> connect(const std::string& bus);
    ~BusClient();
    BusClient(const BusClient&) = delete;
    BusClient& operator=(const BusClient&) = delete;

    Outcome<std::string> stringProperty(const char* interface, const char* name);
    Outcome<double> doubleProperty(const char* interface, const char* name);
    Outcome<bool> boolProperty(const char* interface, const char* name);
    Outcome<uint32_t> uint32Property(const char* interface, const char* name);
    Outcome<uint64_t> uint64Property(const char* interface, const char* name);
    Outcome<std::vector<double>> doublesProperty(const char* interface, const char* name);
    // Every property of an interface at once (Properties.GetAll), as JSON.
    Outcome<nlohmann::json> allProperties(const char* interface);

    // Calls a method; append (optional) adds the arguments to the message.
    using Appender = std::function<int(sd_bus_message*)>;
    Outcome<BusMessage> call(const char* interface, const char* method,
                             const Appender& append = {});

    // Subscribes to a signal of accelcald's object; the handler runs from
    // process().  The handler must not throw (sd-bus calls it from C).
    using SignalHandler = std::function<void(sd_bus_message*)>;
    Outcome<void> onSignal(const char* interface, const char* member, SignalHandler handler);

    // Dispatches what has arrived, without blocking.
    Outcome<void> process();
    int fd() const;
    short events() const;

    const std::string& busName() const { return name_; }

    // A bus peer as people know it, from the bus's credentials of its unique
    // name: "alice (uid 1000), calib-wizard[4242]"; the name itself if the
    // bus will not say.
    std::string describePeer(const std::string& uniqueName);

private:
    struct Subscription;
    BusClient(SdBusPtr bus, std::string name);
    Outcome<BusMessage> getProperty(const char* interface, const char* name, const char* type);
    template <typename T, typename Wire = T>
    Outcome<T> basicProperty(const char* interface, const char* name, const char* type);
    Failure describe(const sd_bus_error& error, int code, const std::string& what) const;

    SdBusPtr bus_;
    std::string name_;
    std::vector<std::unique_ptr<Subscription>> subscriptions_;
};

// The exit code for a D-Bus error name: the one table (bus_client.cpp).
ExitCode exitCodeForBusError(std::string_view name);

// A connection, and every property of some interfaces read over it.
struct ConnectedProperties {
    std::unique_ptr<BusClient> client;
    nlohmann::json properties; // keyed by interface
};
Outcome<ConnectedProperties> connectAndRead(const std::string& bus,
                                            std::initializer_list<const char*> interfaces);

// Connects and reads every property of these interfaces, keyed by interface.
Outcome<nlohmann::json> readProperties(const std::string& bus,
                                       std::initializer_list<const char*> interfaces);

// a{sv} <-> JSON, for Start() options and Fit() results.  Arrays of doubles
// become JSON arrays; strings that hold JSON (Fit()'s "report") stay strings.
int appendVardict(sd_bus_message* m, const nlohmann::json& object);
Outcome<nlohmann::json> readVardict(sd_bus_message* m);

} // namespace accel::cli
