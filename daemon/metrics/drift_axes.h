// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <optional>
#include <span>

#include "metrics/metrics_snapshot.h"

namespace accel {

/*
 * The drift watch measures |a| - g per orientation; a dashboard wants it per
 * axis.  An offset that moved by d along axis k raises |a| - g by d on the
 * +k face and lowers it by d on the -k face, so the estimate for k is half
 * the difference of the two faces' errors (one face seen: that face's, signed
 * by the face).  Rests within 25 degrees of the axis count as its faces;
 * nullopt while neither face was seen.  The scale drift, which raises both
 * faces alike, cancels.
 */
std::array<std::optional<double>, 3> driftPerAxis(std::span<const RestError> rests);

} // namespace accel
