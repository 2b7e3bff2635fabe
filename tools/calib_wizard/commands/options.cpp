// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/options.h"

#include <cmath>
#include <optional>
#include <ostream>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "accelcal-config.h"
#include "capture/capture.h"
#include "clients/bus_client.h"
#include "clients/exit_code.h"
#include "commands/thermal_recording.h"
#include "fit/gravity.h"

namespace accel::cli {

namespace {

// A range written as people write it ("1 to 120 s"), not as CLI11 does (all
// 309 digits of the largest double for an open end).
std::string human(double value) {
    return fmt::format("{:g}", value);
}

CLI::Validator between(double low, double high, const std::string& unit) {
    std::string range = human(low) + " to " + human(high) + (unit.empty() ? "" : " " + unit);
    return CLI::Validator(
        [=](const std::string& text) -> std::string {
            double value = 0;
            if (!CLI::detail::lexical_cast(text, value))
                return "'" + text + "' is not a number";
            if (!(value >= low && value <= high))
                return "'" + text + "' is out of range: expected " + range;
            return {};
        },
        range);
}

CLI::Validator above(double low, const std::string& unit) {
    return CLI::Validator(
        [=](const std::string& text) -> std::string {
            double value = 0;
            if (!CLI::detail::lexical_cast(text, value))
                return "'" + text + "' is not a number";
            if (!(value > low) || !std::isfinite(value))
                return "'" + text + "' is out of range: expected more than " + human(low) + " " +
                       unit;
            return {};
        },
        "more than " + human(low) + " " + unit);
}

// --json, --json=pretty, --json=short (as systemd's tools).
CLI::Option* addJson(CLI::App* app, std::string& format, const std::string& what) {
    return app->add_flag("--json{pretty}", format, what + " (--json=short: one line)")
        ->check(CLI::IsMember({"pretty", "short"}));
}

void addGravityOptions(CLI::App* app, GravityOptions& gravity) {
    auto* g = app->add_option("--g", gravity.value,
                              "Local gravity in m/s^2, 9.7 to 9.9 (e.g. 9.8067); default: the "
                              "daemon's configured value")
                  ->check(between(kMinLocalGravity, kMaxLocalGravity, "m/s^2"));
    auto* latitude = app->add_option("--latitude", gravity.latitudeDeg,
                                     "Latitude in degrees, -90 to 90, to compute local gravity "
                                     "(WGS-84)")
                         ->check(between(-90.0, 90.0, "degrees"));
    auto* altitude = app->add_option("--altitude", gravity.altitudeM,
                                     "Altitude in metres above sea level, -500 to 9000 (with "
                                     "--latitude; default 0)")
                         ->check(between(-500.0, 9000.0, "m"));
    g->excludes(latitude);
    altitude->needs(latitude);
}

// What the numbers of a file are (resolveUnits(): calibrate() checks them
// against g): --units, and how counts become m/s^2, --scale and
// --count-offset.  Each subcommand says what they mean for it.
CLI::Option* addUnitsOption(CLI::App* app, std::optional<std::string>& units,
                            const std::string& help) {
    return app->add_option("--units", units, help)->check(CLI::IsMember({"counts", "g", "m/s2"}));
}

std::vector<CLI::Option*> addCountOptions(CLI::App* app, std::optional<double>& scale,
                                          std::optional<double>& countOffset,
                                          const std::string& scaleHelp,
                                          const std::string& countOffsetHelp) {
    return {app->add_option("--scale", scale, scaleHelp)->check(CLI::PositiveNumber),
            app->add_option("--count-offset", countOffset, countOffsetHelp)
                ->check(CLI::Range(-65536.0, 65536.0))};
}

void addUnitOptions(CLI::App* app, FitFileOptions& fit) {
    addUnitsOption(app, fit.units,
                   "What the values are: counts, g or m/s2 (default: "
                   "the file's own, else detected and said)");
    addCountOptions(app, fit.scale, fit.countOffset,
                    "m/s^2 per count (default: the file's, else the "
                    "MPU6050's at +-2 g)",
                    "Subtract this from every count (offset-binary data: 32768)");
    app->add_flag("--means", fit.means, "FILE holds one mean per pose (CSV ax,ay,az)");
}

// The gyroscope's readings (fit --gyro, noise): their own file, their unit
// and scale.
void addGyroOptions(CLI::App* app, FitFileOptions& fit, const std::string& fileHelp,
                    const std::string& unitsHelp, const std::string& scaleHelp) {
    app->add_option("--gyro-file", fit.gyroFile, fileHelp);
    app->add_option("--gyro-units", fit.gyroUnits, unitsHelp)
        ->check(CLI::IsMember({"rad/s", "deg/s", "counts"}));
    app->add_option("--gyro-scale", fit.gyroScale, scaleHelp)->check(CLI::PositiveNumber);
}

// --bus takes a well-known bus or a D-Bus address ("unix:path=...").
std::string checkBus(const std::string& value) {
    if (value == "system" || value == "session" || value.find(':') != std::string::npos)
        return {};
    return "expected system, session or a D-Bus address such as unix:path=/run/bus";
}

} // namespace

std::expected<Options, int> parseOptions(int argc, const char* const* argv, std::ostream& out,
                                         std::ostream& err) {
    Options options;
    CLI::App app{"Calibrate the MPU6050 accelerometer served by accelcald, and inspect it.",
                 "calib-wizard"};
    app.set_version_flag("--version", ACCELCAL_VERSION);
    // Bare calib-wizard is status, as timedatectl and hostnamectl.
    app.require_subcommand(0, 1);
    app.footer("Exit status: 0 ok, 1 rejected or failed, 2 usage, 3 daemon unreachable, 4 not "
               "authorized, 5 no device, 6 busy, 7 cancelled, 8 bad input file. See "
               "calib-wizard(1).\n");
    auto* bus = app.add_option("--bus", options.bus,
                               "Bus to reach accelcald on: system, session or a D-Bus address")
                    ->check(CLI::Validator(checkBus, "BUS"))
                    ->capture_default_str();
    std::string host, machine;
    auto* hostOption =
        app.add_option("-H,--host", host, "Reach accelcald on [USER@]HOST's system bus, over ssh");
    auto* machineOption = app.add_option("-M,--machine", machine,
                                         "Reach accelcald in a local container's system bus");
    hostOption->excludes(bus)->excludes(machineOption);
    machineOption->excludes(bus);
    addJson(&app, options.jsonFormat, "Print status as JSON");

    auto* run = app.add_subcommand("run", "Guide a person through the calibration poses");
    run->add_option("--poses", options.run.poses,
                    "Number of poses: 9, 12 or 18 (12 and 18 estimate the accuracy)")
        ->check(CLI::IsMember({9u, 12u, 18u}))
        ->capture_default_str();
    run->add_option("--seconds", options.run.seconds,
                    "Seconds of still data per pose, 1 to 120; default: the daemon's (3)")
        ->check(between(1.0, 120.0, "s"));
    run->add_flag("--any-order", options.run.anyOrder,
                  "Show the poses still to do and capture whichever one the board rests in "
                  "(default: one pose after the other, as drawn)");
    addGravityOptions(run, options.run.gravity);
    auto* yes = run->add_flag("--yes,-y", options.run.yes,
                              "Ask nothing: capture each pose when it is still, save the result");
    run->add_flag("--no,-n", options.run.no,
                  "Ask nothing: capture each pose when it is still, discard the result")
        ->excludes(yes);
    run->add_option("--export", options.run.exportPath,
                    "Also write the capture (accelcal-capture/1) to this file");
    addJson(run, options.jsonFormat,
            "Print the result as JSON on stdout at the end; questions go to the terminal");

    auto* status = app.add_subcommand("status", "Show the daemon, the sensor and the wizard");
    addJson(status, options.jsonFormat, "Print JSON");

    auto* show = app.add_subcommand("show", "Show the calibration in use");
    auto* showJson = addJson(show, options.jsonFormat, "Print JSON");
    show->add_option("--format", options.showFormat,
                     "Write it as that tool's parameters: ardupilot (INS_ACC*), px4 (CAL_ACC0_*), "
                     "imu_tk (misalignment, scale, bias) or json; caveats where the tool's model "
                     "is smaller")
        ->check(CLI::IsMember({"json", "ardupilot", "px4", "imu_tk"}))
        ->excludes(showJson);

    auto* reset = app.add_subcommand(
        "reset", "Stop using the calibration (readings become raw); it stays in the history");
    reset->add_flag("--yes,-y", options.yes, "Do not ask for confirmation");

    auto* history = app.add_subcommand(
        "history", "List the calibrations accelcald keeps (newest first), to restore one");
    addJson(history, options.jsonFormat, "Print JSON");

    auto* restore =
        app.add_subcommand("restore", "Make a calibration from the history the one in use");
    restore
        ->add_option("ID", options.restoreId,
                     "Its id, or the start of it (4 characters or more), as history shows")
        ->required();

    auto* watch = app.add_subcommand("watch", "Stream corrected readings from the daemon");
    watch->add_option("--count,-n", options.watch.count, "Stop after N readings (0: never)")
        ->capture_default_str();
    watch
        ->add_option("--rate", options.watch.rateHz,
                     "Readings per second to ask for, more than 0 Hz; default: every sample")
        ->check(above(0, "Hz"));
    watch->add_flag("--raw", options.watch.raw, "Also show the uncorrected values");
    watch->add_option("--socket", options.watch.socketPath,
                      "Readings socket (default: the daemon's ReadingsSocket property)");
    addJson(watch, options.jsonFormat, "Print the socket's JSON lines as they come");

    auto* fit = app.add_subcommand("fit", "Fit a calibration offline from a capture file");
    fit->add_option("FILE", options.fit.file, "accelcal-capture/1 JSON or a CSV recording")
        ->required();
    addGravityOptions(fit, options.fit.gravity);
    addUnitOptions(fit, options.fit);
    fit->add_flag("--gyro", options.fit.gyro,
                  "Also fit the gyroscope (bias, scale, misalignment) from the recording's "
                  "gx, gy, gz columns and the moves between its rests");
    addGyroOptions(fit, options.fit,
                   "The gyroscope's readings in a file of their own (imu_tk's \"t gx gy gz\"), "
                   "row for row with FILE; implies --gyro",
                   "What the gyroscope's values are: rad/s, deg/s or counts (default: "
                   "detected and said)",
                   "rad/s per gyroscope count (default: the MPU6050's at +-250 deg/s)");
    addJson(fit, options.jsonFormat, "Print JSON");

    // noise reads a file as fit does, with the same options (options.fit).
    auto* noise = app.add_subcommand(
        "noise", "The noise of a board at rest, from a still recording: Allan deviation figures");
    noise
        ->add_option("FILE", options.fit.file,
                     "A still recording (CSV with a rate, or imu_tk's \"t ax ay az\")")
        ->required();
    addGyroOptions(noise, options.fit,
                   "The gyroscope's readings in a file of their own, row for row with FILE",
                   "What the gyroscope's values are: rad/s, deg/s or counts",
                   "rad/s per gyroscope count");
    addCountOptions(noise, options.fit.scale, options.fit.countOffset,
                    "m/s^2 per accelerometer unit (default: what makes the rest read g)",
                    "Subtract this from every accelerometer count (offset-binary data: 32768)");
    addJson(noise, options.jsonFormat, "Print JSON");

    auto* check = app.add_subcommand(
        "check", "Score a calibration on data it was not fitted on: FILE, or live poses");
    check->add_option("FILE", options.check.file,
                      "A capture, recording or means file (none: live, turn the board)");
    check->add_option("--calibration", options.check.calibration,
                      "Calibration to check: a store file or fit --json output (default: the "
                      "one in use)");
    check->add_option("--max-mg", options.check.maxMg, "Exit 1 when an orientation is off by more")
        ->check(CLI::PositiveNumber);
    addUnitsOption(check, options.check.units, "What FILE's values are: counts, g or m/s2");
    addCountOptions(check, options.check.scale, options.check.countOffset,
                    "m/s^2 per count of FILE", "Subtract this from every count of FILE");
    check->add_flag("--means", options.check.means, "FILE holds one mean per pose");
    check
        ->add_option("--seconds", options.check.seconds,
                     "Live: seconds still before an orientation is scored")
        ->check(between(1.0, 60.0, "s"));
    check->add_option("--count,-n", options.check.count, "Live: stop after N orientations");
    check->add_option("--socket", options.check.socketPath,
                      "Live: readings socket (default: the daemon's ReadingsSocket)");
    addJson(check, options.jsonFormat, "Print JSON");

    auto* report = app.add_subcommand(
        "report",
        "Draw the calibration (poses, orientations, thermal model, drift, gyro bias) as SVG/HTML");
    report->add_option("--output,-o", options.report.output, "FILE.svg, or FILE.html")->required();
    report->add_option("--calibration", options.report.calibration,
                       "fit, check or show --json output, or accelcald's store file, offline "
                       "(default: accelcald's)");
    report->add_option("--capture", options.report.capture, "The capture its poses came from");
    report->add_option("--check", options.report.check, "check --json output: its orientations");
    report->add_option("--thermal", options.report.thermal, "thermal --json output");

    auto* exportCommand = app.add_subcommand(
        "export", "Write the capture of the session in progress to a file (its owner only; "
                  "run --export keeps a run's capture)");
    exportCommand
        ->add_option("PATH", options.exportPath, "The file to create for the capture (a new file)")
        ->required();

    auto* thermal = app.add_subcommand(
        "thermal", "Fit the offset's drift with temperature while the board rests and warms or "
                   "cools, and store it with the calibration");
    thermal->add_option("--recording", options.thermal.recording,
                        "The recording's file (default " + std::string(kDefaultThermalRecording) +
                            ")");
    thermal
        ->add_option("--min-span", options.thermal.minSpanC,
                     "degC of warming or cooling to record before the fit, 2 to 80")
        ->check(between(2.0, 80.0, "degC"))
        ->capture_default_str();
    thermal
        ->add_option("--interval", options.thermal.intervalS,
                     "Seconds of still readings per recorded mean, 1 to 600")
        ->check(between(1.0, 600.0, "s"))
        ->capture_default_str();
    auto* resume = thermal->add_flag("--resume", options.thermal.resume,
                                     "Continue the recording in the file (after a stop or a "
                                     "reboot)");
    thermal
        ->add_flag("--finish", options.thermal.finish,
                   "Record nothing: fit the recording as it is and apply the result")
        ->excludes(resume);
    thermal->add_flag("--dry-run", options.thermal.dryRun,
                      "Fit and report, but do not store the result");
    thermal->add_option("--socket", options.thermal.socketPath,
                        "Readings socket (default: the daemon's ReadingsSocket)");
    // Offline (issue 26): a recording or a table, no daemon.
    auto* thermalFit =
        thermal->add_option("--fit", options.thermal.fitFile,
                            "Fit FILE offline, no daemon: an accelcal-thermal/2 or /1 recording "
                            "or a CSV/whitespace table with ax, ay, az and temp_c columns");
    for (CLI::Option* online : {resume, thermal->get_option("--finish")})
        thermalFit->excludes(online);
    thermal
        ->add_option("--reference-temperature", options.thermal.referenceC,
                     "--fit: the calibration's temperature, degC (default: --calibration's)")
        ->check(between(kDieTemperatureMinC, kDieTemperatureMaxC, "degC"))
        ->needs(thermalFit);
    thermal
        ->add_option("--calibration", options.thermal.calibration,
                     "--fit: fit --json or show --json output: its temperature_c and scale")
        ->needs(thermalFit);
    addUnitsOption(thermal, options.thermal.units, "--fit: counts, g or m/s2")->needs(thermalFit);
    for (CLI::Option* counts :
         addCountOptions(thermal, options.thermal.scale, options.thermal.countOffset,
                         "--fit: m/s^2 per count", "--fit: subtract this from every count"))
        counts->needs(thermalFit);
    thermal
        ->add_option("--format", options.thermal.exportFormat,
                     "--fit: px4 prints PX4's temperature-compensation parameters (TC_A*)")
        ->check(CLI::IsMember({"px4"}))
        ->needs(thermalFit);
    addJson(thermal, options.jsonFormat,
            "Print the result as JSON on stdout; progress goes to stderr");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // CLI11 reports through exceptions; they end here, at the edge.
        // A word where a command belongs is an unknown command, said so.
        if (dynamic_cast<const CLI::ExtrasError*>(&e) && app.get_subcommands().empty()) {
            for (const std::string& word : app.remaining()) {
                if (!word.starts_with("-")) {
                    err << "calib-wizard: unknown command '" << word
                        << "'; see calib-wizard --help\n";
                    return std::unexpected(toInt(ExitCode::Usage));
                }
            }
        }
        int code = app.exit(e, out, err);
        return std::unexpected(code == 0 ? 0 : toInt(ExitCode::Usage));
    }

    options.json = !options.jsonFormat.empty();
    if (!host.empty())
        options.bus = std::string(kHostPrefix) + host;
    else if (!machine.empty())
        options.bus = std::string(kMachinePrefix) + machine;

    if (run->parsed())
        options.command = Command::Run;
    else if (status->parsed())
        options.command = Command::Status;
    else if (show->parsed())
        options.command = Command::Show;
    else if (reset->parsed())
        options.command = Command::Reset;
    else if (history->parsed())
        options.command = Command::History;
    else if (restore->parsed())
        options.command = Command::Restore;
    else if (watch->parsed())
        options.command = Command::Watch;
    else if (fit->parsed())
        options.command = Command::Fit;
    else if (check->parsed())
        options.command = Command::Check;
    else if (exportCommand->parsed())
        options.command = Command::Export;
    else if (thermal->parsed())
        options.command = Command::Thermal;
    else if (report->parsed())
        options.command = Command::Report;
    else if (noise->parsed())
        options.command = Command::Noise;
    return options;
}

} // namespace accel::cli
