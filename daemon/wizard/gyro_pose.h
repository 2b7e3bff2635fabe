// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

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

} // namespace accel
