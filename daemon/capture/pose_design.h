// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/units.h" // axisName(), the signed axis poses are named by
#include "fit/model.h"

namespace accel {

/*
 * One pose of a calibration design.  `direction` is the unit specific-force
 * direction in the sensor frame, i.e. the sensor axis that points up: the
 * board lying flat, component side up, reads +g on z, so its direction is
 * (0, 0, 1).  Labels and instructions are for people; the fit never trusts
 * them (a pose is identified from its data).
 */
struct PoseSpec {
    std::string label;       // "+Z up", "tilt +X+Y"
    Vec3 direction;          // unit vector, sensor frame
    std::string instruction; // one sentence for the person holding the board
    bool tilt = false;       // a tilted pose (between two faces), held at about 45 degrees
};

/*
 * The supported designs:
 *   9: the paper's six faces plus three ~45 degree tilts in three different
 *      planes (+X/+Y, +Y/+Z, +Z/+X);
 *  12: six faces plus two tilts per plane, of opposite diagonal (so each
 *      cross-axis term is seen with both signs); its first nine poses are
 *      the 9-pose design, in the same order;
 *  18: six faces plus all twelve edges.
 * Any other count gives an empty vector.
 */
std::vector<PoseSpec> poseDesign(unsigned count);

// True for the pose counts poseDesign() supports.
bool isSupportedPoseCount(unsigned count);

/*
 * Whether a measured reading (any length, m/s^2 or counts) plausibly is the
 * given pose.  A face must lie within `toleranceDeg` of its axis.  A tilt is
 * held by hand, so it matches anywhere in its plane (within `toleranceDeg`
 * of it) between 20 and 70 degrees from both of its faces, in the right
 * quadrant.  Returns the angle from the pose's nominal direction on a
 * match.
 */
std::optional<double> poseMatchAngle(const PoseSpec& pose, const Vec3& measured,
                                     double toleranceDeg);

/*
 * The pose of the design that the measured reading matches (the closest one
 * when several do), or nullopt when it matches none.
 */
std::optional<size_t> matchPose(std::span<const PoseSpec> design, const Vec3& measured,
                                double toleranceDeg);

// Default tolerance for matchPose(): generous, a person places the board.
inline constexpr double kPoseToleranceDeg = 25.0;

// Angle in degrees between two non-zero vectors.
double angleBetweenDeg(const Vec3& a, const Vec3& b);

} // namespace accel
