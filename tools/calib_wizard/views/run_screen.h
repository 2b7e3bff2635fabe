// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "fit/model.h"
#include "views/terminal.h"

namespace accel::cli {

// A pose as DescribePose() gives it.
struct PoseInfo {
    std::string label;
    std::string instruction;
    Vec3 direction = Vec3::UnitZ();
};

// Everything the screen shows during a run, as the session last saw it.
struct RunSnapshot {
    unsigned pose = 0; // 1-based, 0 when none is asked for
    unsigned poseCount = 0;
    std::string state; // the wizard's State property
    double progress = 0;
    std::optional<PoseInfo> poseInfo;
    std::optional<Vec3> reading; // uncorrected, m/s^2
    bool moving = false;
    unsigned captured = 0;
    std::string message; // the last event, e.g. "Pose 3 rejected: ..."
    // Sensor.Temperature and its trend (capture/temperature_trend.h): unset
    // for a device without the channel, the rate until 30 s are seen.
    std::optional<double> temperatureC;
    std::optional<double> temperatureRate; // degC per minute
    bool warming = false;                  // |rate| above 0.5 degC/min
    bool keys = false;                     // whether key presses are read (a terminal, no --yes)
    bool anyOrder = false;
    std::string gravity;                // "Gravity: ... from --g.", shown until the first capture
    std::vector<std::string> posesLeft; // any order: the poses still to do, "2 -Z up"
};

// "Any order: still to do: 2 -Z up, 5 +Y up"; empty unless in any order.
std::string renderPosesLeftLine(const RunSnapshot& snapshot);

// The heading of a pose: number, label, target direction, instruction and
// drawing.  "Target: ... (x, y, z)" is also what scripts follow.
std::vector<std::string> renderPoseHeader(unsigned pose, unsigned count, const PoseInfo& info);

// Whether the daemon accepts `reading` (uncorrected, m/s^2) as the pose:
// within kPoseToleranceDeg of a face, or anywhere along a tilt's arc.
bool withinTolerance(const PoseInfo& pose, const Vec3& reading);

// "Tilt error  12.3 degrees, raise the +X side ... moving"; inside the
// tolerance "good, hold still" instead of a direction.
std::string renderLiveLine(const RunSnapshot& snapshot);

// "Sensor temperature 31.4 degC, steady", or while it changes faster than
// 0.5 degC/min the warning "Still warming up: ..."; empty without one.
std::string renderTemperatureLine(const RunSnapshot& snapshot);

/*
 * The whole terminal screen, laid out for `size`: every line wrapped at
 * spaces to the width, and at most rows - 1 lines, so that a redraw never
 * scrolls.  Drawn for 80x24; on a smaller terminal the drawing loses its
 * caption, then goes (the Target line still says the pose), then the blank
 * lines go.  The pose title is always there.  `colour` makes the title bold
 * and the hold-still line green.
 */
std::vector<std::string> renderScreen(const RunSnapshot& snapshot, TerminalSize size = {},
                                      bool colour = false);

/*
 * Plain output, for pipes, files and serial consoles: the same information
 * as lines that are printed once, when something changes.  No cursor
 * movement, no colour.
 */
class PlainLog {
public:
    std::vector<std::string> update(const RunSnapshot& snapshot,
                                    std::chrono::steady_clock::time_point now);
    // On a terminal of this many rows (TERM=dumb), a pose whose drawing
    // would push its title off the screen is shown without the drawing.
    void setRows(unsigned rows) { rows_ = rows; }

private:
    unsigned rows_ = 0; // 0: not a terminal, no limit
    unsigned shownPose_ = 0;
    std::string shownState_;
    std::string shownMessage_;
    std::string shownPosesLeft_;
    bool shownWarming_ = false;
    int shownQuarter_ = -1;
    double shownTilt_ = -1;
    std::chrono::steady_clock::time_point tiltShownAt_{};
};

} // namespace accel::cli
