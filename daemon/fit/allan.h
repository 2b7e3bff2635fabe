// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "base/result.h"

/*
 * The noise of a sensor at rest, as an Allan deviation (issue 24, item 5):
 * IEEE Std 952-1997's figures, read off the overlapping Allan deviation
 * sigma(tau) of one axis's readings x_i sampled at `rateHz`:
 *
 *     theta_k = sum_{i<k} x_i / rateHz         (angle, or velocity)
 *     sigma^2(tau = m / rateHz) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2
 *                                 / (2 tau^2 (N - 2m))
 *
 * - white noise (the gyro's angle random walk, the accelerometer's velocity
 *   random walk) falls as tau^-1/2; its coefficient N is sigma(1 s) on the
 *   line of slope -1/2 through the curve at the shortest tau where its
 *   slope is -1/2 (within 0.1);
 * - bias instability B is the curve's floor, sigma_min / 0.664, at the tau
 *   where it is reached.
 *
 * The units are those of x: rad/s gives N in rad/s/sqrt(Hz) = rad/sqrt(s)
 * and B in rad/s.  Conversions to the datasheet's units are the caller's.
 */
namespace accel::fit {

struct AllanPoint {
    double tau = 0;   // s
    double sigma = 0; // the units of x
};

// sigma(tau) at about ten taus a decade, from one sample period to a third
// of the recording (beyond, fewer than three independent clusters).
std::vector<AllanPoint> allanDeviation(std::span<const double> x, double rateHz);

struct NoiseFigures {
    double whiteNoise = 0;         // N: sigma at 1 s of the -1/2 line; units of x * sqrt(s)
    double biasInstability = 0;    // B: units of x
    double biasInstabilityTau = 0; // s, where the floor is
    // The floor is the last point: the recording is too short to see where
    // the curve turns up again, and B is an upper bound.
    bool floorAtLongestTau = false;
};

/*
 * The two figures from a curve.  Fails on fewer than 100 samples or a
 * non-finite value: a figure from less says nothing.
 */
Result<NoiseFigures> noiseFigures(std::span<const double> x, double rateHz);

} // namespace accel::fit
