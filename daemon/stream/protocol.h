// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <expected>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <accelcal/wire.h>

#include "base/units.h"
#include "sensor/reading.h"

namespace accel {

// What HELLO and CALIBRATION lines announce.
struct StreamInfo {
    std::string device;
    double rateHz = 0;
    bool calibrated = false;
    std::string calibrationId; // empty when not calibrated
    // The sensor's state as on D-Bus (Sensor.State: "streaming", "idle",
    // "waiting-for-samples", "no-device", "error"), so that a client can tell
    // an unplugged sensor from a stalled stream; empty: not announced.
    std::string state;
    // What a client that asks for no latency gets (accelcald.conf `latency`),
    // and the most any client is granted: the daemon batches that much
    // anyway (docs/socket-protocol.md, "Latency").
    double defaultLatencyMs = kDefaultLatencyMs;
    // The device has a die temperature channel: ACCEL records of clients
    // that asked for it carry a number, not null.
    bool temperature = false;
    // The device has a gyro that accelcald reads: ACCEL records of clients
    // that asked for it carry numbers, not null.
    bool gyro = false;
};

} // namespace accel

/*
 * The readings-socket wire protocol, version 1 (docs/socket-protocol.md),
 * as pure functions: encoders for every server line and binary record, and
 * the parser of client commands.  No I/O here, so that tests can check the
 * exact bytes and the server only moves them.
 */
namespace accel::stream {

// The versions HELLO carries (include/accelcal/wire.h says what each minor
// version added).
inline constexpr int kProtocolVersion = ACCELCAL_WIRE_PROTOCOL;
inline constexpr int kProtocolMinor = ACCELCAL_WIRE_PROTOCOL_MINOR;
// The clock of t_ns: the IIO timestamp channel's, which the driver takes from
// the device's current_timestamp_clock (CLOCK_REALTIME unless someone changed
// it; accelcald never does), or CLOCK_REALTIME read by accelcald where the
// device has no timestamp channel.  Named as current_timestamp_clock names it.
inline constexpr std::string_view kTimestampClock = "realtime";
inline constexpr std::string_view kUnits = "m/s^2";
// JSON values are rounded to 1e-6 m/s^2, far below one count of the sensor
// (0.000598 m/s^2 at +-2 g), which keeps lines short.
inline constexpr double kJsonScale = 1e6;
// Temperatures to 1e-3 degC: the MPU6050's step is 1/340 degC.
inline constexpr double kTemperatureJsonScale = 1e3;

enum class WireFormat { Json, Binary };

std::string_view formatName(WireFormat format);

// Binary records: their layout is include/accelcal/wire.h's, named here for
// the encoder.
namespace binary {
inline constexpr uint8_t kMagic0 = ACCELCAL_WIRE_MAGIC0;
inline constexpr uint8_t kMagic1 = ACCELCAL_WIRE_MAGIC1;
inline constexpr uint8_t kVersion = ACCELCAL_WIRE_BINARY_VERSION;
inline constexpr size_t kHeaderSize = ACCELCAL_WIRE_HEADER_SIZE;

enum class RecordType : uint8_t {
    Accel = ACCELCAL_WIRE_ACCEL,
    AccelRaw = ACCELCAL_WIRE_ACCEL_RAW,
    Text = ACCELCAL_WIRE_TEXT,
    AccelTemp = ACCELCAL_WIRE_ACCEL_TEMP,
    AccelRawTemp = ACCELCAL_WIRE_ACCEL_RAW_TEMP,
    AccelGyro = ACCELCAL_WIRE_ACCEL_GYRO,
    AccelRawGyro = ACCELCAL_WIRE_ACCEL_RAW_GYRO,
    AccelTempGyro = ACCELCAL_WIRE_ACCEL_TEMP_GYRO,
    AccelRawTempGyro = ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO,
    AccelGyroRaw = ACCELCAL_WIRE_ACCEL_GYRO_RAW,
    AccelRawGyroRaw = ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW,
    AccelTempGyroRaw = ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW,
    AccelRawTempGyroRaw = ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW,
};

inline constexpr size_t kAccelSize = ACCELCAL_WIRE_ACCEL_SIZE;
inline constexpr size_t kAccelRawSize = ACCELCAL_WIRE_ACCEL_RAW_SIZE;
inline constexpr size_t kAccelTempSize = ACCELCAL_WIRE_ACCEL_TEMP_SIZE;
inline constexpr size_t kAccelRawTempSize = ACCELCAL_WIRE_ACCEL_RAW_TEMP_SIZE;
inline constexpr size_t kGyroSize = ACCELCAL_WIRE_GYRO_SIZE;
inline constexpr size_t kGyroRawSize = ACCELCAL_WIRE_GYRO_RAW_SIZE;
} // namespace binary

// Appends the record of `reading` in the given format (a JSON line ends in
// '\n'); `temp` adds the die temperature, `gyro` the gyroscope (rad/s),
// `gyroRaw` the gyroscope uncorrected after it (only with `gyro`).
void appendAccelJson(std::string& out, const Reading& reading, bool raw, bool temp = false,
                     bool gyro = false, bool gyroRaw = false);
void appendAccelBinary(std::string& out, const Reading& reading, bool raw, bool temp = false,
                       bool gyro = false, bool gyroRaw = false);

// Control messages, built as JSON text without the trailing newline.
struct ClientView {
    WireFormat format = WireFormat::Json;
    bool enabled = true;
    bool raw = false;
    bool temp = false;
    bool gyro = false;
    // The gyro uncorrected as well (watch "gyro_raw"); it brings the gyro's
    // own fields with it, whatever `gyro` says.
    bool gyroRaw = false;
    unsigned decimation = 1;
    double latencyMs = 0; // granted (latencyFor()); 0: the device rate is unknown yet

    // The records carry gx, gy, gz (HELLO and WATCH "gyro").
    bool gyroFields() const { return gyro || gyroRaw; }
};
std::string helloJson(const StreamInfo& info, const ClientView& view);
std::string watchJson(const StreamInfo& info, const ClientView& view);
std::string calibrationJson(const StreamInfo& info);
std::string deviceJson(const StreamInfo& info);
std::string droppedJson(uint64_t count);
std::string pongJson(std::string_view idJson);
// `code` is a stable token for programs ("bad-json", "unknown-command", ...).
std::string errorJson(std::string_view code, std::string_view message);

// Frames a control message for the client's current format: a line, or a
// binary Text record.
void appendControl(std::string& out, WireFormat format, std::string_view json);

// Readings delivered to a client at `requestedHz` out of `deviceHz`: every
// n-th one.  0 or unknown rates mean every reading.
unsigned decimationFor(double deviceHz, double requestedHz);

/*
 * The latency a client is granted: the readings it gets are at most this
 * old when the daemon sends them (plus the time to wake up and send).  The
 * sensor is read in refills of `samples` samples, so the grant is a whole
 * number of sample periods: the request rounded down, at least one period,
 * at most the default (0 asks for the default).  `samples` is 0 when the
 * rate is not known yet; `ms` is then the request bounded by the default.
 */
struct LatencyGrant {
    size_t samples = 0;
    double ms = 0;
};
LatencyGrant latencyFor(double deviceHz, double defaultMs, double requestedMs);

// Commands, one JSON object per line.  Unknown keys are ignored (newer
// clients talking to an older server); wrong types are errors.
struct WatchCommand {
    std::optional<bool> enable;
    std::optional<double> rateHz; // 0: the device rate
    std::optional<bool> raw;
    std::optional<bool> temp;
    std::optional<bool> gyro;
    std::optional<bool> gyroRaw;
    std::optional<WireFormat> format;
    std::optional<double> latencyMs; // 0: the default
};
struct HelloCommand {};
struct PingCommand {
    std::string idJson; // the "id" member as JSON text, echoed in PONG; empty if absent
};
using Command = std::variant<WatchCommand, HelloCommand, PingCommand>;

struct CommandError {
    std::string code;
    std::string message;
};

std::expected<Command, CommandError> parseCommand(std::string_view line);

} // namespace accel::stream
