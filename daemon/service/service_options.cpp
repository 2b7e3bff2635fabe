// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/service_options.h"

#include <cerrno>
#include <map>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "accelcal-config.h"
#include "api.h"
#include "base/log.h"

namespace accel {

namespace {

// One line of --help per setting; the names come from the store so that the
// file and the flags can never disagree on what exists.
const std::map<std::string_view, std::string_view> kHelp = {
    {"uri", "libiio context URI: local:, ip:HOST"},
    {"device", "IIO device name (default: first of the inv_mpu6050 family)"},
    {"rate", "sampling rate asked of the driver, Hz"},
    {"socket", "readings socket path"},
    {"calibration", "calibration store path"},
    {"bus", "system, session or a D-Bus address (unix:path=...)"},
    {"log-level", "err, warning, notice, info, debug or 0-7"},
    {"gravity", "local gravity, m/s^2"},
    {"latitude", "latitude in degrees, for the local gravity"},
    {"altitude", "altitude in metres, for the local gravity"},
    {"max-clients", "readings-socket connection limit"},
    {"apply-mount-matrix", "rotate readings by in_accel_mount_matrix (true/false)"},
    {"queue-limit", "bytes queued per socket client before readings are dropped"},
    {"stall-timeout", "seconds before a socket client that reads nothing is cut off"},
    {"drift-bound", "RMS of |a| - g in mg above which the drift watch advises recalibration"},
    {"refine-offset", "refit the offset from the drift watch's rests and save it (true/false)"},
    {"hardware-offsets", "Save writes the offset to the chip's registers (true/false)"},
    {"latency", "ms a socket client's readings may wait, unless it asks for less"},
    {"idle-timeout", "seconds unused before the sensor is turned off (0: never)"},
    {"history", "calibrations kept for calib-wizard restore, 1 to 100"},
    {"metrics-dir",
     "directory for accelcal.prom (node exporter's textfile collector); off if unset"},
    {"gyroscope", "read the gyro in the same buffer where the device has one (true/false)"},
    {"refine-gyro-bias",
     "subtract the gyro bias measured over the board's rests, never saved (true/false)"},
};

} // namespace

ParsedCommandLine parseCommandLine(int argc, char** argv) {
    ParsedCommandLine parsed;
    CommandLine& cl = parsed.commandLine;
    cl.configPath = api::kDefaultConfigPath;

    CLI::App app{"accelcald: calibrates and serves an MPU6050 accelerometer"};
    app.set_version_flag("--version", std::string(ACCELCAL_VERSION));
    CLI::Option* config =
        app.add_option("--config", cl.configPath, "configuration file")->capture_default_str();

    std::vector<std::pair<std::string, std::string>> values;
    const auto names = daemonSettingNames();
    values.reserve(names.size());
    std::vector<CLI::Option*> options;
    for (std::string_view name : names) {
        values.emplace_back(std::string(name), std::string());
        auto help = kHelp.find(name);
        options.push_back(app.add_option("--" + std::string(name), values.back().second,
                                         help != kHelp.end() ? std::string(help->second) : ""));
    }

    // CLI11 reports through exceptions; they stop here, in main's thread,
    // far from any C callback.
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        parsed.exitCode = app.exit(e);
        return parsed;
    }
    cl.configGiven = config->count() > 0;
    for (size_t i = 0; i < options.size(); ++i)
        if (options[i]->count() > 0)
            cl.settings.push_back(values[i]);
    return parsed;
}

Result<DaemonConfig> loadEffectiveConfig(const CommandLine& commandLine) {
    DaemonConfig config;
    Result<DaemonConfig> file = loadDaemonConfig(commandLine.configPath);
    if (file) {
        config = std::move(*file);
    } else if (file.error().code == -ENOENT && !commandLine.configGiven) {
        log::info("No {}, using the defaults", commandLine.configPath);
    } else {
        return fail(file.error(), fmt::format("Failed to load {}", commandLine.configPath));
    }
    for (const auto& [name, value] : commandLine.settings) {
        Result<void> applied = applyDaemonSetting(config, name, value);
        if (!applied)
            return fail(applied.error(), fmt::format("Invalid option --{}", name));
    }
    return config;
}

} // namespace accel
