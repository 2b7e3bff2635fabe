// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/pose_design.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace accel {

namespace {

// A signed sensor axis: +X is {0, +1}, -Z is {2, -1}.
struct Axis {
    int index;
    int sign;
};

Vec3 axisVector(Axis axis) {
    Vec3 v = Vec3::Zero();
    v[axis.index] = axis.sign;
    return v;
}

PoseSpec face(Axis up) {
    PoseSpec pose;
    pose.label = axisName(up.index, up.sign) + " up";
    pose.direction = axisVector(up);
    if (up.index == 2) {
        pose.instruction = up.sign > 0
                               ? "Lay the board flat, component side up (+Z pointing up)."
                               : "Lay the board flat, upside down (component side down, -Z up).";
    } else {
        pose.instruction = "Stand the board on its " + axisName(up.index, -up.sign) +
                           " edge so that " + axisName(up.index, up.sign) + " points straight up.";
    }
    return pose;
}

// A tilt of about 45 degrees between two faces: both `a` and `b` point
// half up.  The person rests the board on the edge between -a and -b.
PoseSpec tilt(Axis a, Axis b) {
    PoseSpec pose;
    pose.label = axisName(a.index, a.sign) + axisName(b.index, b.sign) + " tilt";
    pose.direction = (axisVector(a) + axisVector(b)).normalized();
    pose.instruction = "Rest the board on the edge between its " + axisName(a.index, -a.sign) +
                       " and " + axisName(b.index, -b.sign) +
                       " sides, tilted about 45 degrees, so " + "that " +
                       axisName(a.index, a.sign) + " and " + axisName(b.index, b.sign) +
                       " both point half up (anywhere from 20 to 60 degrees is fine).";
    pose.tilt = true;
    return pose;
}

constexpr Axis kPX{0, 1}, kNX{0, -1}, kPY{1, 1}, kNY{1, -1}, kPZ{2, 1}, kNZ{2, -1};

double radToDeg(double rad) {
    return rad * 180.0 / std::numbers::pi;
}

} // namespace

bool isSupportedPoseCount(unsigned count) {
    return count == 9 || count == 12 || count == 18;
}

std::vector<PoseSpec> poseDesign(unsigned count) {
    if (!isSupportedPoseCount(count))
        return {};

    // Faces first, in the order a person turns the board over most easily.
    std::vector<PoseSpec> design = {face(kPZ), face(kNZ), face(kPX),
                                    face(kNX), face(kPY), face(kNY)};
    switch (count) {
    case 9:
        // The paper's three tilts, one in each plane: together with the
        // faces they observe all three cross-axis terms.
        design.push_back(tilt(kPX, kPY));
        design.push_back(tilt(kPY, kPZ));
        design.push_back(tilt(kPZ, kPX));
        break;
    case 12:
        // Two tilts per plane, on both diagonals, so each cross-axis term
        // is seen with both signs.  The first nine are the 9-pose design,
        // in its order: a session of nine grows to twelve (Extend) with
        // the poses it has keeping their numbers.
        design.push_back(tilt(kPX, kPY));
        design.push_back(tilt(kPY, kPZ));
        design.push_back(tilt(kPZ, kPX));
        design.push_back(tilt(kPX, kNY));
        design.push_back(tilt(kNY, kPZ));
        design.push_back(tilt(kPZ, kNX));
        break;
    case 18:
        // All twelve edges.
        for (Axis a : {kPX, kNX})
            for (Axis b : {kPY, kNY})
                design.push_back(tilt(a, b));
        for (Axis a : {kPY, kNY})
            for (Axis b : {kPZ, kNZ})
                design.push_back(tilt(a, b));
        for (Axis a : {kPZ, kNZ})
            for (Axis b : {kPX, kNX})
                design.push_back(tilt(a, b));
        break;
    }
    return design;
}

double angleBetweenDeg(const Vec3& a, const Vec3& b) {
    // atan2 of cross and dot is accurate at small angles, unlike acos.
    return radToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

std::optional<double> poseMatchAngle(const PoseSpec& pose, const Vec3& measured,
                                     double toleranceDeg) {
    const double norm = measured.norm();
    if (!std::isfinite(norm) || norm <= 0)
        return std::nullopt;
    const double angle = angleBetweenDeg(pose.direction, measured);
    if (!pose.tilt)
        return angle <= toleranceDeg ? std::optional(angle) : std::nullopt;

    // The two faces a tilt lies between are the non-zero components of its
    // direction; the third axis is the normal of its plane.
    int axes[2];
    int n = 0;
    int normalAxis = 0;
    for (int i = 0; i < 3; ++i) {
        if (std::abs(pose.direction[i]) > 1e-6 && n < 2)
            axes[n++] = i;
        else
            normalAxis = i;
    }
    if (n != 2)
        return std::nullopt;

    const double outOfPlane =
        radToDeg(std::asin(std::clamp(std::abs(measured[normalAxis]) / norm, 0.0, 1.0)));
    if (outOfPlane > toleranceDeg)
        return std::nullopt;

    // In-plane angle from the first face towards the second, each taken
    // with the sign the design asks for.
    const double u = measured[axes[0]] * (pose.direction[axes[0]] > 0 ? 1 : -1);
    const double v = measured[axes[1]] * (pose.direction[axes[1]] > 0 ? 1 : -1);
    const double inPlane = radToDeg(std::atan2(v, u));
    constexpr double kMinTiltDeg = 20.0;
    constexpr double kMaxTiltDeg = 70.0;
    if (inPlane < kMinTiltDeg || inPlane > kMaxTiltDeg)
        return std::nullopt;
    return angle;
}

std::optional<size_t> matchPose(std::span<const PoseSpec> design, const Vec3& measured,
                                double toleranceDeg) {
    std::optional<size_t> best;
    double bestAngle = 0;
    for (size_t i = 0; i < design.size(); ++i) {
        const auto angle = poseMatchAngle(design[i], measured, toleranceDeg);
        if (angle && (!best || *angle < bestAngle)) {
            best = i;
            bestAngle = *angle;
        }
    }
    return best;
}

} // namespace accel
