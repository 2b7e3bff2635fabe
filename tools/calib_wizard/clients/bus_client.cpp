// SPDX-License-Identifier: LGPL-2.1-or-later
#include "clients/bus_client.h"

#include <cerrno>
#include <cstring>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>
#include <poll.h>
#include <pwd.h>
#include <unistd.h>

#include "api.h"

namespace accel::cli {

namespace {

struct BusErrorGuard {
    sd_bus_error error = SD_BUS_ERROR_NULL;
    ~BusErrorGuard() { sd_bus_error_free(&error); }
};

/*
 * The one table from the daemon's error vocabulary (its D-Bus error names,
 * daemon/bus/bus_error.cpp) and the bus's own errors to calib-wizard's exit
 * codes.  Names not listed are a refusal: ExitCode::Failed.
 */
struct ErrorExit {
    std::string_view name;
    ExitCode code;
};
constexpr ErrorExit kErrorExits[] = {
    {"org.freedesktop.DBus.Error.ServiceUnknown", ExitCode::Unreachable},
    {"org.freedesktop.DBus.Error.NameHasNoOwner", ExitCode::Unreachable},
    {"org.freedesktop.DBus.Error.NoReply", ExitCode::Unreachable},
    {"org.freedesktop.DBus.Error.Disconnected", ExitCode::Unreachable},
    {"org.freedesktop.DBus.Error.UnknownObject", ExitCode::Unreachable},
    {api::kErrorNotAuthorized, ExitCode::NotAuthorized},
    {"org.freedesktop.DBus.Error.AccessDenied", ExitCode::NotAuthorized},
    {"org.freedesktop.DBus.Error.InteractiveAuthorizationRequired", ExitCode::NotAuthorized},
    {api::kErrorNoDevice, ExitCode::NoDevice},
    {api::kErrorBusy, ExitCode::Busy},
    {api::kErrorInvalidArgs, ExitCode::Usage},
    {"org.freedesktop.DBus.Error.InvalidArgs", ExitCode::Usage},
    {api::kErrorInvalidState, ExitCode::Failed},
    {api::kErrorRejected, ExitCode::Failed},
    {api::kErrorStoreFailed, ExitCode::Failed},
};

} // namespace

std::string escapeForTerminal(std::string_view text) {
    std::string out;
    for (unsigned char c : text.substr(0, 64)) {
        if (c < 0x20 || c == 0x7f || c == '\\')
            out += fmt::format("\\x{:02x}", c);
        else
            out += static_cast<char>(c);
    }
    return out;
}

std::string describeBus(const std::string& bus) {
    if (bus == "system" || bus == "session")
        return "the " + bus + " bus";
    if (bus.starts_with(kHostPrefix))
        return "the system bus of " + bus.substr(kHostPrefix.size());
    if (bus.starts_with(kMachinePrefix))
        return "the system bus of container " + bus.substr(kMachinePrefix.size());
    return "the bus at " + bus;
}

struct BusClient::Subscription {
    SignalHandler handler;
    SdBusSlotPtr slot;

    // The C trampoline: nothing may escape into sd-bus.
    static int dispatch(sd_bus_message* m, void* userdata, sd_bus_error*) noexcept {
        try {
            static_cast<Subscription*>(userdata)->handler(m);
        } catch (...) {
            // A broken handler must not take down the bus loop; the signal is
            // lost, the properties polled next tick still show the state.
        }
        return 0;
    }
};

BusClient::BusClient(SdBusPtr bus, std::string name)
    : bus_(std::move(bus)), name_(std::move(name)) {
}

BusClient::~BusClient() {
    // The match slots before the bus they are attached to.
    subscriptions_.clear();
}

Outcome<std::unique_ptr<BusClient>> BusClient::connect(const std::string& bus) {
    sd_bus* opened = nullptr;
    int r;
    if (bus == "system") {
        r = sd_bus_open_system(&opened);
    } else if (bus == "session") {
        r = sd_bus_open_user(&opened);
    } else if (bus.starts_with(kHostPrefix)) {
        // -H [user@]host: over ssh, as systemctl -H.
        r = sd_bus_open_system_remote(&opened, bus.substr(kHostPrefix.size()).c_str());
    } else if (bus.starts_with(kMachinePrefix)) {
        // -M machine: a local container's system bus, as systemctl -M.
        r = sd_bus_open_system_machine(&opened, bus.substr(kMachinePrefix.size()).c_str());
    } else {
        r = sd_bus_new(&opened);
    }
    SdBusPtr handle(opened);
    bool address = bus != "system" && bus != "session" && !bus.starts_with(kHostPrefix) &&
                   !bus.starts_with(kMachinePrefix);
    if (r >= 0 && address) {
        r = sd_bus_set_address(handle.get(), bus.c_str());
        if (r >= 0)
            r = sd_bus_set_bus_client(handle.get(), 1);
        if (r >= 0)
            r = sd_bus_start(handle.get());
    }
    if (r < 0) {
        return failure(ExitCode::Unreachable,
                       fmt::format("Failed to connect to {}: {}. Is D-Bus running? Use --bus to "
                                   "pick another bus.",
                                   describeBus(bus), std::strerror(-r)));
    }
    // Let polkit ask for a password on a terminal instead of refusing outright.
    if (isatty(STDIN_FILENO))
        sd_bus_set_allow_interactive_authorization(handle.get(), 1);
    return std::unique_ptr<BusClient>(new BusClient(std::move(handle), bus));
}

ExitCode exitCodeForBusError(std::string_view name) {
    for (const ErrorExit& entry : kErrorExits)
        if (entry.name == name)
            return entry.code;
    return ExitCode::Failed;
}

Failure BusClient::describe(const sd_bus_error& error, int code, const std::string& what) const {
    std::string name = error.name ? error.name : "";
    std::string detail = error.message ? error.message : std::strerror(code > 0 ? code : -code);
    ExitCode exit = exitCodeForBusError(name);
    // No reply at all: the connection broke or timed out.
    if (name.empty() && (code == -ECONNRESET || code == -ENOTCONN || code == -ETIMEDOUT))
        exit = ExitCode::Unreachable;
    switch (exit) {
    case ExitCode::Unreachable:
        return {ExitCode::Unreachable,
                fmt::format("Failed to {}: accelcald is not running on {} ({}). Start it with "
                            "'systemctl start accelcald', or pass --bus to reach a test daemon.",
                            what, describeBus(name_), detail)};
    case ExitCode::NotAuthorized:
        return {ExitCode::NotAuthorized,
                fmt::format("Failed to {}: not authorized ({}). Run it as root (sudo "
                            "calib-wizard ...) or ask an administrator to grant the polkit "
                            "action {}.",
                            what, detail, api::kPolkitActionCalibrate)};
    case ExitCode::NoDevice:
        return {ExitCode::NoDevice,
                fmt::format("Failed to {}: accelcald has no MPU6050 ({}). Check the wiring and "
                            "that the inv_mpu6050 driver is loaded (ls /sys/bus/iio/devices/).",
                            what, detail)};
    case ExitCode::Busy:
        return {ExitCode::Busy,
                fmt::format("Failed to {}: another calibration is in progress ({}). Wait for it "
                            "to finish; 'calib-wizard status' shows who owns it.",
                            what, detail)};
    case ExitCode::Usage:
        return {ExitCode::Usage, fmt::format("Failed to {}: {}", what, detail)};
    default:
        return {ExitCode::Failed, fmt::format("Failed to {}: {}", what, detail)};
    }
}

Outcome<BusMessage> BusClient::getProperty(const char* interface, const char* name,
                                           const char* type) {
    BusErrorGuard error;
    sd_bus_message* reply = nullptr;
    int r = sd_bus_get_property(bus_.get(), api::kBusName, api::kObjectPath, interface, name,
                                &error.error, &reply, type);
    if (r < 0)
        return std::unexpected(describe(error.error, r, fmt::format("read property {}", name)));
    return BusMessage(reply);
}

// Wire is what sd-bus writes for the type: an int for "b", a pointer for "s".
template <typename T, typename Wire>
Outcome<T> BusClient::basicProperty(const char* interface, const char* name, const char* type) {
    auto reply = getProperty(interface, name, type);
    if (!reply)
        return std::unexpected(reply.error());
    Wire value{};
    if (sd_bus_message_read(reply->get(), type, &value) < 0)
        return failure(ExitCode::Failed, fmt::format("Failed to parse property {}", name));
    if constexpr (std::is_pointer_v<Wire>)
        return T(value ? value : "");
    else
        return static_cast<T>(value);
}

Outcome<std::string> BusClient::stringProperty(const char* interface, const char* name) {
    return basicProperty<std::string, const char*>(interface, name, "s");
}

Outcome<double> BusClient::doubleProperty(const char* interface, const char* name) {
    return basicProperty<double>(interface, name, "d");
}

Outcome<bool> BusClient::boolProperty(const char* interface, const char* name) {
    return basicProperty<bool, int>(interface, name, "b");
}

Outcome<uint32_t> BusClient::uint32Property(const char* interface, const char* name) {
    return basicProperty<uint32_t>(interface, name, "u");
}

Outcome<uint64_t> BusClient::uint64Property(const char* interface, const char* name) {
    return basicProperty<uint64_t>(interface, name, "t");
}

Outcome<std::vector<double>> BusClient::doublesProperty(const char* interface, const char* name) {
    auto reply = getProperty(interface, name, "ad");
    if (!reply)
        return std::unexpected(reply.error());
    const void* data = nullptr;
    size_t size = 0;
    if (sd_bus_message_read_array(reply->get(), 'd', &data, &size) < 0)
        return failure(ExitCode::Failed, fmt::format("Failed to parse property {}", name));
    const auto* values = static_cast<const double*>(data);
    return std::vector<double>(values, values + size / sizeof(double));
}

Outcome<nlohmann::json> BusClient::allProperties(const char* interface) {
    auto reply = call("org.freedesktop.DBus.Properties", "GetAll",
                      [&](sd_bus_message* m) { return sd_bus_message_append(m, "s", interface); });
    if (!reply)
        return std::unexpected(reply.error());
    return readVardict(reply->get());
}

Outcome<BusMessage> BusClient::call(const char* interface, const char* method,
                                    const Appender& append) {
    sd_bus_message* request = nullptr;
    int r = sd_bus_message_new_method_call(bus_.get(), &request, api::kBusName, api::kObjectPath,
                                           interface, method);
    BusMessage owned(request);
    if (r >= 0 && append)
        r = append(request);
    if (r < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to build the {} call: {}", method, std::strerror(-r)));

    BusErrorGuard error;
    sd_bus_message* reply = nullptr;
    // Fit() on 18 poses and polkit dialogs take a while: a generous timeout.
    r = sd_bus_call(bus_.get(), request, 120 * 1000 * 1000ULL, &error.error, &reply);
    if (r < 0)
        return std::unexpected(describe(error.error, r, fmt::format("call {}", method)));
    return BusMessage(reply);
}

Outcome<void> BusClient::onSignal(const char* interface, const char* member,
                                  SignalHandler handler) {
    auto subscription = std::make_unique<Subscription>();
    subscription->handler = std::move(handler);
    sd_bus_slot* slot = nullptr;
    int r = sd_bus_match_signal(bus_.get(), &slot, api::kBusName, api::kObjectPath, interface,
                                member, &Subscription::dispatch, subscription.get());
    subscription->slot.reset(slot);
    if (r < 0)
        return failure(ExitCode::Unreachable,
                       fmt::format("Failed to subscribe to {}: {}", member, std::strerror(-r)));
    subscriptions_.push_back(std::move(subscription));
    return {};
}

Outcome<void> BusClient::process() {
    for (;;) {
        int r = sd_bus_process(bus_.get(), nullptr);
        if (r < 0)
            return failure(ExitCode::Unreachable,
                           fmt::format("Lost the connection to {}: {}", describeBus(name_),
                                       std::strerror(-r)));
        if (r == 0)
            return {};
    }
}

std::string BusClient::describePeer(const std::string& uniqueName) {
    if (uniqueName.empty())
        return uniqueName;
    sd_bus_creds* creds = nullptr;
    if (sd_bus_get_name_creds(bus_.get(), uniqueName.c_str(),
                              SD_BUS_CREDS_UID | SD_BUS_CREDS_PID | SD_BUS_CREDS_COMM |
                                  SD_BUS_CREDS_AUGMENT,
                              &creds) < 0)
        return uniqueName;
    uid_t uid = 0;
    pid_t pid = 0;
    const char* comm = nullptr;
    std::string text;
    if (sd_bus_creds_get_uid(creds, &uid) >= 0) {
        struct passwd entry {};
        struct passwd* found = nullptr;
        char buffer[1024];
        if (getpwuid_r(uid, &entry, buffer, sizeof(buffer), &found) == 0 && found)
            text = fmt::format("{} (uid {})", escapeForTerminal(found->pw_name), uid);
        else
            text = fmt::format("uid {}", uid);
    }
    if (sd_bus_creds_get_pid(creds, &pid) >= 0) {
        // comm is the peer's own choice: escaped before it reaches a terminal.
        bool named = sd_bus_creds_get_comm(creds, &comm) >= 0 && comm;
        text += fmt::format("{}{}[{}]", text.empty() ? "" : ", ",
                            named ? escapeForTerminal(comm) : "pid", pid);
    }
    sd_bus_creds_unref(creds);
    return text.empty() ? uniqueName : text + " (" + uniqueName + ")";
}

int BusClient::fd() const {
    return sd_bus_get_fd(bus_.get());
}

short BusClient::events() const {
    int events = sd_bus_get_events(bus_.get());
    return events < 0 ? POLLIN : static_cast<short>(events);
}

Outcome<ConnectedProperties> connectAndRead(const std::string& bus,
                                            std::initializer_list<const char*> interfaces) {
    auto client = BusClient::connect(bus);
    if (!client)
        return std::unexpected(client.error());
    ConnectedProperties connected{std::move(*client), nlohmann::json::object()};
    for (const char* interface : interfaces) {
        auto properties = connected.client->allProperties(interface);
        if (!properties)
            return std::unexpected(properties.error());
        connected.properties[interface] = std::move(*properties);
    }
    return connected;
}

Outcome<nlohmann::json> readProperties(const std::string& bus,
                                       std::initializer_list<const char*> interfaces) {
    auto connected = connectAndRead(bus, interfaces);
    if (!connected)
        return std::unexpected(connected.error());
    return std::move(connected->properties);
}

} // namespace accel::cli
