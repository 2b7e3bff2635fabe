// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>

#include "capture/still_detector.h"
#include "drift/reading_span.h"
#include "fit/thermal.h"
#include "sensor/reading.h"

namespace accel {

/*
 * The gyro's bias from the board's natural rests (issue 24, item 3), as
 * ArduPilot and PX4 measure it whenever the vehicle rests: while the board
 * lies still (the drift watch's still detector on the accelerometer, with its
 * settings) and the gyro is quiet too, the gyro's mean over the rest is its
 * zero-rate output.  Robust and bounded:
 *
 *  - a rest counts from minRestSeconds and is cut at maxRestSeconds, so a
 *    board that never moves still gives fresh evidence;
 *  - within a rest every window of the detector must be quiet on the gyro
 *    too (each axis's spread at most maxGyroStd) and its mean within
 *    maxGyroStep of the rest's first window: a turn that starts while the
 *    accelerometer sees nothing (a spin about the vertical) ends the rest;
 *  - a rest whose mean exceeds maxBias on an axis is no bias (a steady spin)
 *    and is dropped;
 *  - the last kRests rests are kept; the estimate is the mean of those within
 *    agreeRadS of their per-axis median (the inliers), so that a rest taken
 *    during a slow steady spin, which no test of stillness can tell from a
 *    bias, moves nothing as long as the rests that agree outnumber it;
 *  - it is settled (fit to be subtracted) once minRests inliers agree;
 *  - with the gyro's b(T) (setThermal(), the calibration's [gyro-thermal]),
 *    each rest's mean is referred to one temperature Tref before they are
 *    compared and averaged, rest - d(T_rest) + d(Tref): rests of a warming
 *    die then agree, and the estimate is the bias at Tref.  Without a model
 *    (or for a rest without a temperature) the rest is taken as it is.
 *
 * Fixed size, no allocation: sums per window, kRests rest means.
 */
struct GyroBiasOptions {
    StillOptions still;           // the drift watch's (and the wizard's) detector
    double minRestSeconds = 2.0;  // shorter rests are not used (the hand may not have let go)
    double maxRestSeconds = 60.0; // a long rest is cut into rests of this length
    double maxGapSeconds = 1.0;   // a larger step (or one backwards) ends a rest
    double maxGyroStd = 0.01;     // rad/s (0.57 deg/s): a window's spread, each axis
    double maxGyroStep = 0.005;   // rad/s (0.29 deg/s): a window's mean from the rest's first
    double maxBias = 1.4;         // rad/s (80 deg/s): the store's limit on a bias
    double agreeRadS = 0.0035;    // rad/s (0.2 deg/s): an inlier's distance from the median
    unsigned minRests = 3;        // inliers before the estimate is settled
};

// One rest: the gyro's mean (raw, rad/s, no bias removed, not referred to
// any temperature) over it.
struct GyroRest {
    std::array<double, 3> mean{};
    double temperatureC = std::numeric_limits<double>::quiet_NaN(); // the die's mean, NaN: none
    double samples = 0;
    int64_t firstNs = 0, lastNs = 0;
};

struct GyroBiasEstimate {
    // rad/s: the inliers' mean (referred to Tref with a model); NaN until a
    // rest is seen.
    std::array<double, 3> bias{std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::quiet_NaN()};
    unsigned rests = 0;   // the inliers behind it
    unsigned kept = 0;    // the rests kept (inliers and not)
    bool settled = false; // rests >= minRests
    double temperatureC =
        std::numeric_limits<double>::quiet_NaN(); // the inliers' mean die temperature
    uint64_t restsSeen = 0;                       // every rest used since the last reset
    uint64_t rejected = 0;                        // rests dropped as beyond maxBias

    bool known() const { return rests > 0; }
};

class GyroBiasEstimator {
public:
    static constexpr size_t kRests = 9;

    explicit GyroBiasEstimator(const GyroBiasOptions& options = {});

    /*
     * One reading; `applied` is the bias already subtracted from its gyro
     * (added back: the rests are of the raw gyro, whatever is applied).  A
     * reading without a gyro ends the rest in progress.  True when a rest
     * ended and the estimate changed.
     */
    bool add(const Reading& reading, const std::array<double, 3>& applied);
    // The stream stopped: a rest in progress ends here (used when long enough).
    bool flush();
    void reset();
    /*
     * The gyro's b(T) the rests are referred through, to `referenceC` (NaN:
     * the model's own reference, where d is zero); nullopt: none.  The rests
     * kept are referred again at once: true when the estimate changed.
     */
    bool setThermal(const std::optional<ThermalDrift>& drift, double referenceC);

    const GyroBiasEstimate& estimate() const { return estimate_; }
    // The rest used last (samples 0: none yet).
    const GyroRest& last() const { return rests_[(next_ + kRests - 1) % kRests]; }
    const GyroBiasOptions& options() const { return options_; }

private:
    struct Sums : ReadingSpan {
        std::array<double, 3> origin{}, sum{}, squares{};
        double temperatureSum = 0, temperatures = 0;

        void add(int64_t timestampNs, const std::array<double, 3>& gyro, double temperatureC);
        void add(const Sums& other);
        std::array<double, 3> mean() const;
        double maxStd() const;
    };

    bool quiet(const Sums& window) const;
    bool closeRest();
    bool useRest(const Sums& rest);
    void updateEstimate();

    // A rest's mean as the estimate uses it: referred to thermalReferenceC_.
    std::array<double, 3> referred(const GyroRest& rest) const;

    GyroBiasOptions options_;
    std::optional<ThermalDrift> thermal_;
    double thermalReferenceC_ = std::numeric_limits<double>::quiet_NaN();
    StillDetector detector_;
    std::optional<int64_t> lastNs_;
    Sums window_;                          // the detector's window in progress
    Sums rest_;                            // the rest in progress (whole quiet windows)
    std::array<double, 3> restFirst_{};    // its first window's mean
    std::array<GyroRest, kRests> rests_{}; // a ring
    size_t kept_ = 0, next_ = 0;
    GyroBiasEstimate estimate_;
};

} // namespace accel
