// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/sensor_object.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "api.h"
#include "base/log.h"
#include "bus/bus_error.h"
#include "bus/bus_message.h"
#include "bus/emit.h"
#include "bus/object_registration.h"

namespace accel {

const sd_bus_vtable* SensorObject::vtable() {
    // Every method is UNPRIVILEGED for sd-bus: we decide (uid 0 or polkit).
    static const sd_bus_vtable kMethods[] = {
        SD_BUS_METHOD_WITH_ARGS(
            "GetReading", SD_BUS_NO_ARGS,
            SD_BUS_RESULT("(ddd)", corrected, "(ddd)", uncorrected, "t", timestamp_ns),
            (&methodTrampoline<SensorObject, &SensorObject::getReading>),
            SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("Reset", SD_BUS_NO_ARGS, SD_BUS_NO_RESULT,
                                (&methodTrampoline<SensorObject, &SensorObject::reset>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("ListHistory", SD_BUS_NO_ARGS,
                                SD_BUS_RESULT("aa{sv}", entries, "as", skipped),
                                (&methodTrampoline<SensorObject, &SensorObject::listHistory>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("DriftHistory", SD_BUS_NO_ARGS, SD_BUS_RESULT("a(td)", points),
                                (&methodTrampoline<SensorObject, &SensorObject::driftHistory>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS("Restore", SD_BUS_ARGS("s", id), SD_BUS_NO_RESULT,
                                (&methodTrampoline<SensorObject, &SensorObject::restore>),
                                SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_SIGNAL_WITH_ARGS("RecalibrationAdvised", SD_BUS_ARGS("s", reason), 0),
        SD_BUS_METHOD_WITH_ARGS(
            "SetThermalDrift",
            SD_BUS_ARGS("d", reference_c, "d", min_c, "d", max_c, "ad", c1, "ad", c2),
            SD_BUS_NO_RESULT, (&methodTrampoline<SensorObject, &SensorObject::setThermalDrift>),
            SD_BUS_VTABLE_UNPRIVILEGED),
        SD_BUS_METHOD_WITH_ARGS(
            "SetGyroThermalDrift",
            SD_BUS_ARGS("d", reference_c, "d", min_c, "d", max_c, "ad", c1, "ad", c2),
            SD_BUS_NO_RESULT, (&methodTrampoline<SensorObject, &SensorObject::setGyroThermalDrift>),
            SD_BUS_VTABLE_UNPRIVILEGED),
    };
    // The properties from their table, then the methods and the signal.
    static const std::vector<sd_bus_vtable> table =
        propertyVtable(sensorProperties(), &SensorObject::getProperty, kMethods);
    return table.data();
}

SensorObject::SensorObject(sd_bus* bus, CalibratorController& controller,
                           const CalibrationSession& session, PolkitAuthorizer& authorizer)
    : bus_(bus), controller_(controller), session_(session), authorizer_(authorizer) {
}

Result<std::unique_ptr<SensorObject>> SensorObject::create(sd_bus* bus,
                                                           CalibratorController& controller,
                                                           const CalibrationSession& session,
                                                           PolkitAuthorizer& authorizer) {
    std::unique_ptr<SensorObject> object(new SensorObject(bus, controller, session, authorizer));
    Result<void> added = registerInterface(bus, api::kSensorInterface, "Sensor", vtable(),
                                           object.get(), object->slot_);
    if (!added)
        return std::unexpected(added.error());
    return object;
}

void SensorObject::publish(const SensorState& next) {
    const std::vector<const char*> changed = changedSensorProperties(state_, next);
    state_ = next;
    emitPropertiesChanged(bus_, api::kSensorInterface, changed);
}

void SensorObject::setStatus(const SensorStatus& status) {
    SensorState next = state_;
    next.status = status;
    publish(next);
}

namespace {

// NaN (unknown) equals NaN here: no PropertiesChanged for "still unknown".
bool sameTemperature(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

} // namespace

void SensorObject::setTemperature(double celsius) {
    if (sameTemperature(celsius, state_.temperatureC))
        return;
    const auto now = std::chrono::steady_clock::now();
    const bool known = !std::isnan(celsius);
    if (known == !std::isnan(state_.temperatureC) &&
        (std::fabs(celsius - state_.temperatureC) < kTemperatureStepC ||
         now - temperatureAnnounced_ < kTemperatureInterval))
        return;
    state_.temperatureC = celsius;
    temperatureAnnounced_ = now;
    emitPropertiesChanged(bus_, api::kSensorInterface, {"Temperature"});
}

void SensorObject::setCalibration(const CalibrationStatus& calibration) {
    SensorState next = state_;
    next.calibration = calibration;
    publish(next);
}

void SensorObject::setDrift(const DriftStatus& drift) {
    SensorState next = state_;
    next.drift = drift;
    publish(next);
}

void SensorObject::setGyroBias(const GyroBiasStatus& gyroBias) {
    SensorState next = state_;
    next.gyroBias = gyroBias;
    publish(next);
}

void SensorObject::adviseRecalibration(const std::string& reason) {
    int r = sd_bus_emit_signal(bus_, api::kObjectPath, api::kSensorInterface,
                               "RecalibrationAdvised", "s", reason.c_str());
    if (r < 0)
        log::warning("Failed to emit RecalibrationAdvised: {}", strerror(-r));
}

int SensorObject::getProperty(sd_bus*, const char*, const char*, const char* property,
                              sd_bus_message* reply, void* userdata, sd_bus_error* error) noexcept {
    auto* self = static_cast<SensorObject*>(userdata);
    return guardCallback("Sensor property", [&] {
        return appendTableProperty(sensorProperties(), self->state_, property, reply, error);
    });
}

int SensorObject::getReading(sd_bus_message* call, sd_bus_error*) {
    // Answered now, or once an idle sensor has started again.
    controller_.requestReading([this, held = holdMessage(call)](std::optional<Reading> reading) {
        if (!reading) {
            const std::string message =
                state_.status.state == DeviceState::Streaming
                    ? std::string("No reading yet: the sensor has just started")
                    : fmt::format("No reading: the sensor is {}",
                                  deviceStateName(state_.status.state));
            sd_bus_error e = SD_BUS_ERROR_NULL;
            setBusError(&e, api::kErrorNoDevice, message);
            sd_bus_reply_method_error(held.get(), &e);
            sd_bus_error_free(&e);
            return;
        }
        const auto& a = reading->corrected;
        const auto& v = reading->raw;
        sd_bus_reply_method_return(held.get(), "(ddd)(ddd)t", a[0], a[1], a[2], v[0], v[1], v[2],
                                   uint64_t(reading->timestampNs));
    });
    return 1;
}

namespace {
void replyChanged(sd_bus_message* call, Result<void> done);
} // namespace

int SensorObject::setThermalDrift(sd_bus_message* call, sd_bus_error* error) {
    return setDriftModel(call, error, ThermalSensor::Accelerometer);
}

int SensorObject::setGyroThermalDrift(sd_bus_message* call, sd_bus_error* error) {
    return setDriftModel(call, error, ThermalSensor::Gyroscope);
}

int SensorObject::setDriftModel(sd_bus_message* call, sd_bus_error* error, ThermalSensor sensor) {
    // The same arguments and rules for both models: read before
    // authorizing, so that a malformed call is refused without a polkit
    // round trip.
    ThermalDrift drift;
    int r = sd_bus_message_read(call, "ddd", &drift.referenceC, &drift.minC, &drift.maxC);
    if (r < 0)
        return r;
    std::array<size_t, 2> sizes{};
    for (size_t term = 0; term < 2; ++term) {
        const void* data = nullptr;
        r = sd_bus_message_read_array(call, 'd', &data, &sizes[term]);
        if (r < 0)
            return r;
        if (sizes[term] != 0 && sizes[term] != 3 * sizeof(double))
            return setBusError(error, api::kErrorInvalidArgs,
                               "c1 and c2 must hold 3 values each (x, y, z), or none to remove "
                               "the thermal drift");
        for (size_t a = 0; a < 3 && sizes[term]; ++a)
            drift.coefficients[a][term] = static_cast<const double*>(data)[a];
    }
    if ((sizes[0] == 0) != (sizes[1] == 0))
        return setBusError(error, api::kErrorInvalidArgs,
                           "c1 and c2 must both hold 3 values, or both be empty");
    for (size_t a = 0; a < 3; ++a)
        drift.degree[a] = drift.coefficients[a][1] != 0 ? 2 : 1;
    std::optional<ThermalDrift> wanted;
    if (sizes[0] != 0)
        wanted = drift;
    return authorizer_.authorize(
        call, error, [this, sensor, wanted](sd_bus_message* m, sd_bus_error*) {
            controller_.setThermalDrift(sensor, wanted, [held = holdMessage(m)](Result<void> done) {
                replyChanged(held.get(), std::move(done));
            });
            return 1;
        });
}

namespace {

std::string senderName(sd_bus_message* call) {
    const char* sender = sd_bus_message_get_sender(call);
    return sender ? sender : "";
}

// One entry of ListHistory: the record's fields and metrics, and whether it
// is the calibration in use (docs/dbus-api.md).
int appendHistoryEntry(sd_bus_message* m, const CalibrationRecord& record, bool current) {
    std::array<double, 9> matrix{};
    std::array<double, 3> offset{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            matrix[size_t(i * 3 + j)] = record.model.S(i, j);
        offset[size_t(i)] = record.model.O(i);
    }
    int r = 0;
    if ((r = sd_bus_message_open_container(m, 'a', "{sv}")) < 0 ||
        (r = appendDictString(m, "id", record.id)) < 0 ||
        (r = sd_bus_message_append(m, "{sv}", "created", "t",
                                   uint64_t(std::max<int64_t>(record.createdAtUs, 0)))) < 0 ||
        (r = appendDictString(m, "device", record.device)) < 0 ||
        (r = appendDictString(m, "method", record.method)) < 0 ||
        (r = appendDictDouble(m, "scale", record.scale)) < 0 ||
        (r = appendDictDouble(m, "gravity", record.gravity)) < 0 ||
        (r = appendDictDoubles(m, "matrix", matrix)) < 0 ||
        (r = appendDictDoubles(m, "offset", offset)) < 0 ||
        (r = appendDictBool(m, "current", current)) < 0)
        return r;
    if (record.temperatureC && (r = appendDictDouble(m, "temperature", *record.temperatureC)) < 0)
        return r;
    if ((r = sd_bus_message_open_container(m, 'e', "sv")) < 0 ||
        (r = sd_bus_message_append(m, "s", "metrics")) < 0 ||
        (r = sd_bus_message_open_container(m, 'v', "a{sd}")) < 0 ||
        (r = sd_bus_message_open_container(m, 'a', "{sd}")) < 0)
        return r;
    for (const auto& [name, value] : record.metrics)
        if ((r = sd_bus_message_append(m, "{sd}", name.c_str(), value)) < 0)
            return r;
    if ((r = sd_bus_message_close_container(m)) < 0 ||
        (r = sd_bus_message_close_container(m)) < 0 || (r = sd_bus_message_close_container(m)) < 0)
        return r;
    return sd_bus_message_close_container(m);
}

// The reply to a change that completes off the loop (Reset, Restore,
// SetThermalDrift, SetGyroThermalDrift): its error's kind names the D-Bus
// error.
void replyChanged(sd_bus_message* call, Result<void> done) {
    if (!done) {
        sd_bus_error e = SD_BUS_ERROR_NULL;
        // A missing history entry is the caller's mistake, not the store's.
        if (done.error().kind == ErrorKind::Failed)
            setBusError(&e, api::kErrorStoreFailed, done.error().message);
        else
            setBusError(&e, done.error());
        sd_bus_reply_method_error(call, &e);
        sd_bus_error_free(&e);
        return;
    }
    sd_bus_reply_method_return(call, "");
}

} // namespace

int SensorObject::reset(sd_bus_message* call, sd_bus_error* error) {
    // Refused before polkit is asked, and again once it answered: the
    // session may have started meanwhile.
    const std::string caller = senderName(call);
    if (Result<void> allowed = session_.checkCalibrationChange(caller, "reset"); !allowed)
        return setBusError(error, allowed.error());
    return authorizer_.authorize(call, error, [this, caller](sd_bus_message* m, sd_bus_error* e) {
        if (Result<void> allowed = session_.checkCalibrationChange(caller, "reset"); !allowed)
            return setBusError(e, allowed.error());
        // The reply follows the store's removal, which runs off the loop.
        controller_.resetCalibration(
            [held = holdMessage(m)](Result<void> done) { replyChanged(held.get(), done); });
        return 1;
    });
}

int SensorObject::restore(sd_bus_message* call, sd_bus_error* error) {
    const char* id = nullptr;
    int r = sd_bus_message_read(call, "s", &id);
    if (r < 0)
        return r;
    std::string wanted = id ? id : "";
    if (wanted.empty() || wanted.size() > 256)
        return setBusError(error, ErrorKind::InvalidArgs,
                           "Failed to restore: give the id of a calibration in the history");
    const std::string caller = senderName(call);
    if (Result<void> allowed = session_.checkCalibrationChange(caller, "restore"); !allowed)
        return setBusError(error, allowed.error());
    return authorizer_.authorize(
        call, error, [this, caller, wanted](sd_bus_message* m, sd_bus_error* e) {
            if (Result<void> allowed = session_.checkCalibrationChange(caller, "restore"); !allowed)
                return setBusError(e, allowed.error());
            controller_.restoreCalibration(wanted, [held = holdMessage(m)](Result<void> done) {
                replyChanged(held.get(), done);
            });
            return 1;
        });
}

int SensorObject::listHistory(sd_bus_message* call, sd_bus_error*) {
    const HistoryListing listing = controller_.calibrationHistory();
    sd_bus_message* raw = nullptr;
    int r = sd_bus_message_new_method_return(call, &raw);
    SdBusMessagePtr reply(raw);
    if (r < 0)
        return r;
    const auto entry = [this](sd_bus_message* m, const HistoryEntry& e) {
        return appendHistoryEntry(m, e.record, e.record.id == state_.calibration.id);
    };
    const auto problem = [](sd_bus_message* m, const std::string& text) {
        return sd_bus_message_append(m, "s", text.c_str());
    };
    if ((r = appendArray(raw, "a{sv}", listing.entries, entry)) < 0 ||
        (r = appendArray(raw, "s", listing.problems, problem)) < 0)
        return r;
    return sd_bus_send(nullptr, raw, nullptr);
}

int SensorObject::driftHistory(sd_bus_message* call, sd_bus_error*) {
    const std::vector<DriftPoint> points = controller_.driftHistory();
    sd_bus_message* raw = nullptr;
    int r = sd_bus_message_new_method_return(call, &raw);
    SdBusMessagePtr reply(raw);
    if (r < 0)
        return r;
    const auto point = [](sd_bus_message* m, const DriftPoint& p) {
        return sd_bus_message_append(m, "(td)", p.atUs, p.rmsMg);
    };
    if ((r = appendArray(raw, "(td)", points, point)) < 0)
        return r;
    return sd_bus_send(nullptr, raw, nullptr);
}

} // namespace accel
