// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <expected>
#include <span>
#include <string>

#include "drift/drift_estimator.h"
#include "fit/gravity.h"
#include "fit/model.h"

namespace accel {

/*
 * Offset refinement (opt-in): the offset is what moves with temperature and
 * age, S hardly (±0.02 %/°C), so with the drift watch's rests in enough
 * orientations O is fitted again with S fixed, minimising |S (V - O')| - g
 * over one typical rest per orientation, as Android's context hub refits an
 * accelerometer's bias from its orientation bins.
 *
 * Three unknowns fit three orientations exactly, so the gain is judged on
 * orientations each fit did not see: leave-one-orientation-out.  The new
 * offset is proposed only when that held-out RMS is below the current one by
 * a clear margin (both a fraction and a floor in mg); otherwise it is
 * refused with the reason.  Proposed, never applied here: the daemon saves it
 * as a new calibration through the normal save path.
 */
struct RefinementOptions {
    double gravity = kStandardGravity; // m/s^2: the calibration's g
    // Enough orientations that every fit without one of them still sees
    // three dimensions; 6 is the faces of a cube.
    unsigned minOrientations = 6;
    // Smallest eigenvalue of the orientations' mean u u^T (1/3 for the six
    // faces or a tetrahedron; 0 when they lie in one plane).
    double minSpread = 0.1;
    // Proposed only when the held-out RMS drops by both.
    double minGainFraction = 0.3;
    double minGainMg = 0.3;
    int maxIterations = 10;
};

struct OffsetRefinement {
    Vec3 offset = Vec3::Zero(); // the refined O, m/s^2 (fitted on every orientation)
    double beforeMg = 0;        // RMS of |a| - g over the orientations, current O
    double heldOutMg = 0;       // the same, each orientation from a fit without it
    double afterMg = 0;         // the same, at the refined O (fitted: optimistic)
    unsigned orientations = 0;
    uint64_t stillPeriods = 0;
};

std::expected<OffsetRefinement, std::string> refineOffset(const CalibrationModel& model,
                                                          std::span<const DriftCluster> clusters,
                                                          const RefinementOptions& options);

} // namespace accel
