// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/daemon_config.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <functional>
#include <set>

#include <fmt/core.h>
#include <sys/un.h>

#include "base/file_read.h"
#include "base/log.h"
#include "base/number_format.h"
#include "fit/gravity.h"
#include "store/calibration_history.h"
#include "store/ini_document.h"

namespace accel {

namespace {

constexpr std::array<std::string_view, 23> kNames = {
    "uri",           "device",           "rate",
    "socket",        "calibration",      "bus",
    "log-level",     "gravity",          "latitude",
    "altitude",      "max-clients",      "apply-mount-matrix",
    "queue-limit",   "stall-timeout",    "drift-bound",
    "refine-offset", "hardware-offsets", "latency",
    "idle-timeout",  "history",          "metrics-dir",
    "gyroscope",     "refine-gyro-bias",
};

constexpr size_t kMaxConfigSize = 64 * 1024;

std::unexpected<Error> bad(std::string_view key, std::string_view value, std::string_view what) {
    return fail(-EINVAL, fmt::format("{}: '{}' is not {}", key, value, what));
}

Result<double> number(std::string_view key, std::string_view value, double min, double max,
                      bool minExclusive, std::string_view what) {
    auto v = parseDouble(value);
    if (!v || (minExclusive ? !(*v > min) : !(*v >= min)) || !(*v <= max))
        return bad(key, value, what);
    return *v;
}

Result<long long> integer(std::string_view key, std::string_view value, long long min,
                          long long max, std::string_view what) {
    auto v = parseInteger(value);
    if (!v || *v < min || *v > max)
        return bad(key, value, what);
    return *v;
}

std::optional<bool> parseBool(std::string_view text) {
    for (std::string_view yes : {"true", "yes", "on", "1"})
        if (text == yes)
            return true;
    for (std::string_view no : {"false", "no", "off", "0"})
        if (text == no)
            return false;
    return std::nullopt;
}

// Printable ASCII without blanks: names, URIs, paths and bus addresses never
// need more, and a stray control character is a typo worth reporting.
bool hasBlank(std::string_view text) {
    for (unsigned char c : text)
        if (c <= 0x20 || c >= 0x7f)
            return true;
    return false;
}

Result<std::string> absolutePath(std::string_view key, std::string_view value, size_t maxLength) {
    if (value.empty() || value.front() != '/' || hasBlank(value) || value.back() == '/')
        return bad(key, value, "an absolute file path");
    if (value.size() > maxLength)
        return bad(key, value, fmt::format("a path of at most {} bytes", maxLength));
    return std::string(value);
}

// `field` = the parsed value (through `convert`), or the parse's error.
template <typename Field, typename Parsed, typename Convert = std::identity>
Result<void> storeSetting(Field& field, const Result<Parsed>& parsed, Convert convert = {}) {
    if (!parsed)
        return std::unexpected(parsed.error());
    field = static_cast<Field>(convert(*parsed));
    return {};
}

uint64_t secondsToUs(double seconds) {
    return uint64_t(std::llround(seconds * 1e6));
}

} // namespace

std::span<const std::string_view> daemonSettingNames() {
    return kNames;
}

Result<void> applyDaemonSetting(DaemonConfig& config, std::string_view key,
                                std::string_view value) {
    if (key == "uri") {
        // Any libiio backend ("local:", "ip:host", "usb:1.2.3", ...);
        // libiio itself says whether it can open it.
        auto colon = value.find(':');
        if (colon == std::string_view::npos || colon == 0 || hasBlank(value))
            return bad(key, value, "a libiio URI such as local: or ip:HOST");
        config.uri = value;
    } else if (key == "device") {
        if (hasBlank(value))
            return bad(key, value, "an IIO device name");
        config.device = value;
    } else if (key == "rate") {
        // The inv_mpu6050 driver accepts 4-1000 Hz; slower rates are for
        // emulated devices and the daemon decimates per client anyway.
        return storeSetting(
            config.rateHz, number(key, value, 0, 1000, true, "a sampling rate in Hz in (0, 1000]"));
    } else if (key == "socket") {
        return storeSetting(config.socketPath,
                            absolutePath(key, value, sizeof(sockaddr_un::sun_path) - 1));
    } else if (key == "calibration") {
        return storeSetting(config.calibrationPath, absolutePath(key, value, 4095));
    } else if (key == "bus") {
        // A D-Bus address always has "transport:key=value".
        if (value != "system" && value != "session" &&
            (value.find(':') == std::string_view::npos ||
             value.find('=') == std::string_view::npos))
            return bad(key, value, "system, session or a D-Bus address like unix:path=/run/x");
        config.bus = value;
    } else if (key == "log-level") {
        if (!log::parseLevel(value))
            return bad(key, value,
                       "a log level (emerg, alert, crit, err, warning, notice, "
                       "info, debug or 0-7)");
        config.logLevel = value;
    } else if (key == "gravity") {
        // The one rule for g (fit/gravity.h): what loads here, Start accepts.
        return storeSetting(
            config.gravity.value,
            number(key, value, kMinLocalGravity, kMaxLocalGravity, false,
                   fmt::format("a local gravity in m/s^2 in [{}, {}] (Earth's surface)",
                               kMinLocalGravity, kMaxLocalGravity)));
    } else if (key == "latitude") {
        return storeSetting(config.gravity.latitudeDeg,
                            number(key, value, kMinLatitudeDeg, kMaxLatitudeDeg, false,
                                   "a latitude in degrees in [-90, 90]"));
    } else if (key == "altitude") {
        return storeSetting(config.gravity.altitudeM,
                            number(key, value, kMinAltitudeM, kMaxAltitudeM, false,
                                   "an altitude in metres in [-500, 10000]"));
    } else if (key == "max-clients") {
        return storeSetting(config.maxClients,
                            integer(key, value, 1, 4096, "a client count in [1, 4096]"));
    } else if (key == "gyroscope") {
        auto v = parseBool(value);
        if (!v)
            return bad(key, value, "true or false");
        config.gyroscope = *v;
    } else if (key == "apply-mount-matrix" || key == "hardware-offsets") {
        auto v = parseBool(value);
        if (!v)
            return bad(key, value, "true or false");
        (key == "hardware-offsets" ? config.hardwareOffsets : config.applyMountMatrix) = *v;
    } else if (key == "queue-limit") {
        return storeSetting(config.queueLimitBytes, integer(key, value, 4096, 64 << 20,
                                                            "a byte count in [4096, 67108864]"));
    } else if (key == "stall-timeout") {
        return storeSetting(config.stallTimeoutUs,
                            number(key, value, 0, 3600, true, "a time in seconds in (0, 3600]"),
                            secondsToUs);
    } else if (key == "drift-bound") {
        // Below 0.1 mg the noise of a rest would advise; a rest beyond 30 mg
        // is dropped as no rest on the ground (drift/drift_estimator.h).
        return storeSetting(config.driftBoundMg, number(key, value, 0.1, 30, false,
                                                        "an RMS of |a| - g in mg in [0.1, 30]"));
    } else if (key == "refine-offset") {
        auto v = parseBool(value);
        if (!v)
            return bad(key, value, "true or false");
        config.refineOffset = *v;
    } else if (key == "refine-gyro-bias") {
        auto v = parseBool(value);
        if (!v)
            return bad(key, value, "true or false");
        config.refineGyroBias = *v;
    } else if (key == "latency") {
        // At most a second: a refill must finish within libiio's timeout.
        return storeSetting(config.latencyMs,
                            number(key, value, 0, 1000, true, "a latency in ms in (0, 1000]"));
    } else if (key == "idle-timeout") {
        return storeSetting(
            config.idleTimeoutUs,
            number(key, value, 0, 86400, false, "a time in seconds in [0, 86400] (0: never)"),
            secondsToUs);
    } else if (key == "history") {
        return storeSetting(
            config.historyLimit,
            integer(key, value, 1, kMaxHistoryLimit,
                    fmt::format("a number of calibrations in [1, {}]", kMaxHistoryLimit)));
    } else if (key == "metrics-dir") {
        return storeSetting(config.metricsDirectory, absolutePath(key, value, 4095));
    } else {
        return fail(-EINVAL, fmt::format("unknown setting '{}'", key));
    }
    return {};
}

Result<DaemonConfig> parseDaemonConfig(std::string_view text, std::string_view name) {
    auto entries = parseIni(text);
    if (!entries)
        return fail(entries.error(), name);

    DaemonConfig config;
    std::vector<std::string> problems;
    std::set<std::string> seen;
    for (const IniEntry& entry : *entries) {
        auto where = fmt::format("{}: line {}", name, entry.line);
        if (entry.section != kDaemonConfigSection) {
            problems.push_back(entry.section.empty()
                                   ? fmt::format("{}: '{}' outside the [{}] section", where,
                                                 entry.key, kDaemonConfigSection)
                                   : fmt::format("{}: unknown section [{}] (only [{}])", where,
                                                 entry.section, kDaemonConfigSection));
            continue;
        }
        if (!seen.insert(entry.key).second) {
            problems.push_back(fmt::format("{}: {} given twice", where, entry.key));
            continue;
        }
        if (auto ok = applyDaemonSetting(config, entry.key, entry.value); !ok)
            problems.push_back(fmt::format("{}: {}", where, ok.error().message));
    }
    if (!problems.empty()) {
        std::string message;
        for (const auto& problem : problems) {
            if (!message.empty())
                message += '\n';
            message += problem;
        }
        return fail(-EINVAL, message);
    }
    return config;
}

Result<DaemonConfig> loadDaemonConfig(const std::string& path) {
    auto text = readFileLimited(path, kMaxConfigSize);
    if (!text)
        return std::unexpected(text.error());
    return parseDaemonConfig(*text, path);
}

} // namespace accel
