// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/bus_service.h"

#include <cstring>

#include <fmt/core.h>

#include "api.h"
#include "base/log.h"

namespace accel {

namespace {

std::unexpected<Error> busFailure(int r, std::string_view what) {
    return fail(r, fmt::format("Failed to {}: {}", what, strerror(-r)));
}

} // namespace

Result<SdBusPtr> connectBus(const std::string& bus) {
    sd_bus* raw = nullptr;
    int r = 0;
    if (bus == "system") {
        r = sd_bus_open_system_with_description(&raw, "accelcald");
    } else if (bus == "session") {
        r = sd_bus_open_user_with_description(&raw, "accelcald");
    } else {
        r = sd_bus_new(&raw);
        SdBusPtr owned(raw);
        if (r < 0)
            return busFailure(r, "allocate a bus connection");
        if ((r = sd_bus_set_address(raw, bus.c_str())) < 0)
            return busFailure(r, fmt::format("use bus address '{}'", bus));
        if ((r = sd_bus_set_bus_client(raw, 1)) < 0 ||
            (r = sd_bus_set_description(raw, "accelcald")) < 0)
            return busFailure(r, "set up the bus connection");
        if ((r = sd_bus_start(raw)) < 0)
            return busFailure(r, fmt::format("connect to bus '{}'", bus));
        return owned;
    }
    SdBusPtr owned(raw);
    if (r < 0)
        return busFailure(r, fmt::format("connect to the {} bus", bus));
    return owned;
}

Result<std::unique_ptr<BusService>> BusService::create(sd_event* event, const std::string& bus,
                                                       CalibratorController& controller,
                                                       CalibrationSession& session) {
    std::unique_ptr<BusService> service(new BusService());
    Result<SdBusPtr> connection = connectBus(bus);
    if (!connection)
        return std::unexpected(connection.error());
    service->bus_ = std::move(*connection);
    sd_bus* b = service->bus_.get();

    int r = sd_bus_attach_event(b, event, SD_EVENT_PRIORITY_NORMAL);
    if (r < 0)
        return busFailure(r, "attach the bus to the event loop");
    // Losing the bus ends the loop: systemd restarts us (Restart=on-failure).
    if ((r = sd_bus_set_exit_on_disconnect(b, 1)) < 0)
        return busFailure(r, "set exit-on-disconnect");

    service->authorizer_ = std::make_unique<PolkitAuthorizer>(b, api::kPolkitActionCalibrate);
    Result<std::unique_ptr<SensorObject>> sensor =
        SensorObject::create(b, controller, session, *service->authorizer_);
    if (!sensor)
        return std::unexpected(sensor.error());
    service->sensor_ = std::move(*sensor);
    Result<std::unique_ptr<WizardObject>> wizard =
        WizardObject::create(b, session, *service->authorizer_);
    if (!wizard)
        return std::unexpected(wizard.error());
    service->wizard_ = std::move(*wizard);

    // The name last: once it is ours, clients may call, and everything
    // they can call exists.
    r = sd_bus_request_name(b, api::kBusName, 0);
    if (r < 0)
        return busFailure(r, fmt::format("acquire the bus name {}", api::kBusName));
    log::info("Acquired bus name {}", api::kBusName);
    return service;
}

BusService::~BusService() {
    // Objects first (they answer pending calls), then the connection.
    wizard_.reset();
    sensor_.reset();
    authorizer_.reset();
}

} // namespace accel
