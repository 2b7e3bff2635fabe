// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <iosfwd>
#include <optional>
#include <string>

#include "fit/gravity.h"

namespace accel::cli {

enum class Command {
    Run,
    Status,
    Show,
    Reset,
    History,
    Restore,
    Watch,
    Fit,
    Export,
    Check,
    Thermal,
    Report,
    Noise
};

// Where local gravity comes from: --g, or --latitude [--altitude].
using GravityOptions = GravitySetting;

struct RunOptions {
    unsigned poses = 9;
    std::optional<double> seconds; // per pose; unset = the daemon's default
    GravityOptions gravity;
    bool anyOrder = false; // whichever pose still to do the board rests in
    bool yes = false;      // no questions: capture automatically, save at the end
    bool no = false;       // no questions: capture automatically, discard at the end
    std::optional<std::string> exportPath; // write the capture here before saving
};

struct WatchOptions {
    unsigned count = 0; // 0 = until interrupted
    std::optional<double> rateHz;
    bool raw = false;
    std::optional<std::string> socketPath; // overrides the daemon's ReadingsSocket
};

struct FitFileOptions {
    std::string file;
    GravityOptions gravity;
    std::optional<std::string> units; // counts, g, m/s2; unset: stated by the file or detected
    std::optional<double> scale;      // m/s^2 per count
    std::optional<double> countOffset;
    bool means = false; // FILE holds one mean per pose
    // The gyroscope's bias, scale and misalignment from the recording's
    // gx, gy, gz columns, or from imu_tk's separate gyro file.
    bool gyro = false;
    std::string gyroFile;
    std::optional<std::string> gyroUnits; // rad/s, deg/s, counts; unset: detected and said
    std::optional<double> gyroScale;      // rad/s per count
};

// report --output FILE: the picture of a calibration (cmd_report.cpp).
struct ReportOptions {
    std::string output;                     // .svg, or .html/.htm for the SVG inline
    std::optional<std::string> calibration; // fit/check/show --json; unset: accelcald's
    std::optional<std::string> capture;     // its poses
    std::optional<std::string> check;       // check --json: the orientations checked
    std::optional<std::string> thermal;     // thermal --json
};

// check [FILE]: a calibration scored on data it was not fitted on.
struct CheckFileOptions {
    std::optional<std::string> file; // unset: live, from the readings socket
    std::optional<std::string> calibration;
    std::optional<double> maxMg;
    std::optional<std::string> units;
    std::optional<double> scale;
    std::optional<double> countOffset;
    bool means = false;
    double seconds = 2.0; // live: still this long to score an orientation
    unsigned count = 0;   // live: stop after N orientations (0: until interrupted)
    std::optional<std::string> socketPath;
};

// thermal: the offset's drift with temperature, recorded at rest.
struct ThermalOptions {
    std::optional<std::string> recording; // unset: kDefaultThermalRecording
    double minSpanC = 10;                 // degC of warming or cooling wanted
    double intervalS = 10;                // seconds of still readings per recorded mean
    bool resume = false;                  // continue the recording there
    bool finish = false;                  // fit the recording as it is, record nothing
    bool dryRun = false;                  // fit and report, apply nothing
    std::optional<std::string> socketPath;
    // --fit FILE: offline, no daemon (thermal_table.h), like `fit`.
    std::optional<std::string> fitFile;
    std::optional<double> referenceC;       // the calibration's temperature
    std::optional<std::string> calibration; // fit --json / show --json: temperature_c, scale
    std::optional<std::string> units;       // counts, g, m/s2
    std::optional<double> scale;            // m/s^2 per count
    std::optional<double> countOffset;
    std::optional<std::string> exportFormat; // px4: PX4's TC_A* parameter file
};

struct Options {
    std::string bus = "system";
    Command command = Command::Status;
    bool json = false;      // any --json
    std::string jsonFormat; // "pretty" or "short" with --json, else empty
    RunOptions run;
    WatchOptions watch;
    FitFileOptions fit;
    CheckFileOptions check;
    ThermalOptions thermal;
    ReportOptions report;
    std::string exportPath;
    std::string restoreId;  // restore ID
    std::string showFormat; // show --format: json, ardupilot, px4, imu_tk; empty: for people
    bool yes = false;       // reset --yes: no question
};

/*
 * Parses the command line.  On --help or a usage error it prints to out/err
 * and returns the exit code to end with (0 for help, 2 for a usage error).
 */
std::expected<Options, int> parseOptions(int argc, const char* const* argv, std::ostream& out,
                                         std::ostream& err);

} // namespace accel::cli
