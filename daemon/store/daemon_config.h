// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "base/result.h"
#include "fit/gravity.h"

/*
 * accelcald's settings, as read from /etc/accelcal/accelcald.conf (INI,
 * parsed by inih).  Every setting is also a command-line flag of the same
 * name: the key `log-level` in section [accelcald] is `--log-level`.  The
 * daemon loads the file first and lays the flags over it; both go through
 * applyDaemonSetting(), so a value means the same in either place.
 * docs/configuration.md lists them all.
 */
namespace accel {

struct DaemonConfig {
    std::string uri = "local:";    // libiio context URI: local:, ip:HOST, usb:..., serial:...
    std::string device;            // IIO device name; empty = first of the mpu6050 family
    double rateHz = 50;            // sampling rate asked of the driver, Hz
    std::string socketPath;        // empty = api::kDefaultSocketPath
    std::string calibrationPath;   // empty = api::kDefaultCalibrationPath
    std::string bus = "system";    // system, session or a D-Bus address (unix:path=...)
    std::string logLevel = "info"; // emerg ... debug, or 0-7
    GravitySetting gravity;        // local g: a value wins over latitude/altitude
    unsigned maxClients = 64;      // readings-socket connection limit
    bool applyMountMatrix = false; // rotate by in_accel_mount_matrix after S, O
    // Save moves the offset into the chip's registers (in_accel_*_calibbias),
    // for every reader of the device; store/hardware_offsets.h.
    bool hardwareOffsets = false;
    // Read the gyro (anglvel x, y, z) in the same buffer where the device
    // has one; false: the accelerometer alone, as on a part without it.
    bool gyroscope = true;
    // Readings-socket tuning; unset = the stream server's defaults.
    std::optional<size_t> queueLimitBytes;  // queue-limit: bytes per client before drops
    std::optional<uint64_t> stallTimeoutUs; // stall-timeout (seconds in the file)
    // The drift watch advises recalibration above this RMS of |a| - g, mg.
    double driftBoundMg = 1.0;
    // Refit O (S fixed) from the drift watch's rests and save it as a new
    // calibration when that clearly helps (opt-in).
    bool refineOffset = false;
    // Subtract the gyro bias estimated from the board's natural rests once
    // enough of them agree (in memory: never written to the store).
    bool refineGyroBias = true;
    // Readings-socket latency of a client that asks for none, and the most
    // granted: ms, the sensor is read in refills of about this much data.
    double latencyMs = kDefaultLatencyMs;
    // With no readings client, no calibration and no GetReading for this
    // long, the sensor is turned off (Sensor.State "idle"); 0: never.
    uint64_t idleTimeoutUs = 30'000'000;
    unsigned historyLimit = 10; // history: calibrations kept for Restore
    // metrics-dir: where accelcal.prom is written for node exporter's
    // textfile collector (daemon/metrics); empty: no metrics.
    std::string metricsDirectory;
};

// The one section of accelcald.conf.
inline constexpr std::string_view kDaemonConfigSection = "accelcald";

// Every key, in the order docs/configuration.md and conf/accelcald.conf list them.
std::span<const std::string_view> daemonSettingNames();

/*
 * Sets `key` (a name from daemonSettingNames()) from text.  Errors name the
 * key and the value: "rate: 'fast' is not a number of Hz in (0, 1000]".
 */
Result<void> applyDaemonSetting(DaemonConfig& config, std::string_view key, std::string_view value);

/*
 * Reads `path` over the defaults above.  Unknown sections and keys, values
 * that do not parse or are out of range, repeated keys and INI syntax errors
 * are all reported (every problem, one per line of the message) with the file
 * and line: "/etc/accelcal/accelcald.conf: line 5: rate: 'fast' is not
 * ...".
 * A missing file gives code -ENOENT: the daemon then runs on defaults.
 */
Result<DaemonConfig> loadDaemonConfig(const std::string& path);

// Same, from text; `name` stands for the file in messages.
Result<DaemonConfig> parseDaemonConfig(std::string_view text, std::string_view name);

} // namespace accel
