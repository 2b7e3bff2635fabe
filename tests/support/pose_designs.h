// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <vector>

#include "fit/model.h"

namespace accel::test {

/*
 * Pose directions (unit specific force in the sensor frame) for tests of the
 * fit.  The product's pose design, with labels and instructions, belongs to
 * daemon/capture (poseDesign()); these are the geometric designs only:
 *  9: the paper's six faces + three tilts of tiltDeg in three different planes;
 * 12: six faces + two tilts per plane;
 * 18: six faces + the twelve edges (45 degrees between two axes).
 * Other counts return an empty vector.
 */
std::vector<Vec3> nominalDesign(unsigned count, double tiltDeg = 40);

// The six faces: +-x, +-y, +-z.
std::vector<Vec3> sixFaces();

} // namespace accel::test
