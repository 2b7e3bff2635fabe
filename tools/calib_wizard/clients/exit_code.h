// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <expected>
#include <string>
#include <utility>

#include "base/text_escape.h"

namespace accel::cli {

/*
 * calib-wizard's exit codes.  They are part of its interface: scripts branch
 * on them, and calib-wizard(1) documents each one.  Keep the numbers stable.
 */
enum class ExitCode : int {
    Ok = 0,
    Failed = 1,        // the calibration was rejected, or the daemon refused the request
    Usage = 2,         // bad command line
    Unreachable = 3,   // accelcald is not running or not on this bus
    NotAuthorized = 4, // changing the calibration needs root or polkit's io.accelcal.calibrate
    NoDevice = 5,      // accelcald runs but has no MPU6050
    Busy = 6,          // another calibration is in progress
    Cancelled = 7,     // the person quit, or discarded the result
    BadInput = 8,      // an input file cannot be read or is not a capture/recording
};

inline int toInt(ExitCode code) {
    return static_cast<int>(code);
}

// A failure that ends the command: what to print and how to exit.  Messages
// say what happened and, where there is one, what to do about it.
struct Failure {
    ExitCode code = ExitCode::Failed;
    std::string message;
};

template <typename T>
using Outcome = std::expected<T, Failure>;

// The message often carries text from a file or the daemon: escaped here,
// once, so that main() can print it as it is.
inline std::unexpected<Failure> failure(ExitCode code, std::string message) {
    return std::unexpected<Failure>(Failure{code, escapeControl(message)});
}

} // namespace accel::cli
