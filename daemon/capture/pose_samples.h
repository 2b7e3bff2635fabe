// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "capture/capture.h"
#include "fit/model.h"

namespace accel {

/*
 * The one rule (issue 26) for which samples of a pose can have come from the
 * sensor.  It serves the offline fit and check (screening), the unit
 * detection, the wizard's live capture and the thermal recording, so that a
 * corrupted line never enters a pose's mean anywhere:
 *  - not a number (NaN, a string in the file): dropped;
 *  - out of range: for counts not an integer or outside int16 (the rails
 *    themselves are saturation, which screening rejects a pose for), for g
 *    and m/s^2 beyond the MPU6050's largest full scale, 16 g;
 *  - a gross outlier: on any axis farther from the pose's median than
 *    kOutlierMads robust standard deviations (1.4826 x MAD) AND than
 *    kOutlierFloor times |median| (1 g for a pose at rest).  The floor keeps
 *    a quiet or quantized pose (MAD of zero) and a hand's settling wobble
 *    (a fraction of a g) from being called outliers: only a value no still
 *    board reads is.
 * A pose is kept when at least half its samples remain (screening).
 */
inline constexpr double kOutlierMads = 10.0;
inline constexpr double kOutlierFloor = 1.0;
// Fewer samples than this give no median worth the name: only range applies.
inline constexpr size_t kMinSamplesForOutliers = 8;

// What the values are, for the range rule.
struct SampleUnits {
    CaptureUnits units = CaptureUnits::Counts;
    double countOffset = 0;
    double scale = 0;       // m/s^2 per unit (for g and m/s^2)
    bool meansOnly = false; // a mean of counts is a fraction, not an integer
};

// How many samples were dropped, and why.
struct DroppedSamples {
    size_t nonNumeric = 0;
    size_t outOfRange = 0;
    size_t outliers = 0;
    size_t malformed = 0; // rows that were not [x, y, z] (counted by the reader)

    size_t total() const { return nonNumeric + outOfRange + outliers + malformed; }
    // "3 not numbers, 1 not integers within int16, 2 gross outliers": only what happened.
    std::string describe(CaptureUnits units) const;
};

// The middle value (the upper one of an even count), found by reordering
// `values`; they must not be empty.
double medianInPlace(std::span<double> values);

// Whether one sample is a number within the sensor's range (no outlier test:
// that needs the pose).
bool sampleInRange(const std::array<double, 3>& sample, const SampleUnits& range);

struct KeptSamples {
    // The samples that can be the sensor's, less countOffset.
    std::vector<std::array<double, 3>> samples;
    DroppedSamples dropped;
};

/*
 * The rule applied to one pose's samples: range first (so that an absurd
 * value does not move the median), then the outlier test.  `malformed` is
 * carried into the count.
 */
KeptSamples keepSensorSamples(std::span<const std::array<double, 3>> samples,
                              const SampleUnits& range, size_t malformed = 0);

/*
 * The mean of the samples that pass the outlier test, before anything is
 * known about the unit (which is detected from these means): non-numbers
 * and gross outliers left out.  Nullopt when no sample is finite.
 */
std::optional<Vec3> robustPoseMean(std::span<const std::array<double, 3>> samples);

} // namespace accel
