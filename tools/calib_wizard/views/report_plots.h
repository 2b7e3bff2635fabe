// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

#include "views/report_model.h"

/*
 * The report's plots, one function each, drawn into the box given (SVG
 * user units).  Every plot has a title, axis titles with units and its
 * series labelled where they are drawn (no legend to hunt for); elements
 * carry classes (bar-before, bar-after, point-used, point-checked, ...) so
 * that tests count them.
 */
namespace accel::cli {

struct Box {
    double x = 0, y = 0, w = 0, h = 0;
};

// |a| - g per pose, in mg: before calibration, or after it with the
// leave-one-out and held-out RMS beside the bars.
std::string poseErrorPlot(const ReportData& data, const Box& box, bool after);
// The orientations used (circles) and checked (triangles) on the unit
// sphere: two discs, z > 0 seen from above, z < 0 from below.
std::string orientationPlot(const ReportData& data, const Box& box);
// O(T) - O(T0) per axis in mg: solid over the measured range, dashed where
// extrapolated (held at the range's ends by the daemon).
std::string thermalPlot(const ReportData& data, const Box& box);
// The drift watch's RMS against its bound: over time where accelcald gave
// its trail (Sensor.DriftHistory), else the current value as a bar.
std::string driftPlot(const ReportData& data, const Box& box);
// The gyro's bias per axis in deg/s (rad/s beside it), +-2 standard
// errors where known.
std::string gyroPlot(const ReportData& data, const Box& box);
// The calibrations kept, newest first.
std::string historyList(const ReportData& data, const Box& box);

} // namespace accel::cli
