// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace accel::cli {

/*
 * How to hold the board for a pose.  A pose is given, as the daemon's
 * DescribePose() gives it, by the specific-force direction in the sensor's
 * frame: the axis that points at the ceiling.  Board flat, chip up reads
 * +g on z: direction (0, 0, 1).
 */

// An ASCII side view of the board in that pose, above a table line: the
// board's outline, the chip, the axis labels, and which way is up.
std::vector<std::string> drawPose(const Eigen::Vector3d& direction);

// "+Z up" for a face; "+Z up, then raise the +X end by 30 degrees" for a tilt.
std::string describeDirection(const Eigen::Vector3d& direction);

// Angle in degrees between where gravity should be and where it is measured.
double tiltErrorDegrees(const Eigen::Vector3d& target, const Eigen::Vector3d& measured);

// Which way to move: "raise the +X side" (empty once within a degree).
std::string tiltHint(const Eigen::Vector3d& target, const Eigen::Vector3d& measured);

} // namespace accel::cli
