// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "fit/model.h"
#include "sensor/sample.h"

namespace accel {

/*
 * The gyro's mean counts over a still pose's samples (issue 24): at rest it
 * reads its zero-rate bias, so each pose the wizard captures measures it,
 * at no cost to the person.  Nullopt when any sample lacks the gyro (the
 * device has none, or a read failed): a partial mean would be biased
 * toward whichever samples had it.
 */
std::optional<Vec3> meanGyroCounts(std::span<const Sample> samples);

/*
 * The same over a still window, less `edgeNs` at either end (at most a
 * quarter of it each): the still detector judges the accelerometer, and a
 * window of it is quiet with a sample or two of a turn at its edge, which
 * the gyro reads at full rate (one sample of a 90 degrees/s turn in a 2 s
 * pose at 50 Hz moves the mean by 0.9 degrees/s).  The moves between the
 * poses reach into the windows by as much (wizard/gyro_moves.h).
 */
std::optional<Vec3> meanStillGyroCounts(std::span<const Sample> samples, int64_t edgeNs);

} // namespace accel
