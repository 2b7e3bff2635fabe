// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/model.h"

namespace accel::cli {

/*
 * The calibration in use when a new one is proposed.  Uncalibrated means
 * readings are raw (S = I, O = 0), which is what the new one is compared to.
 */
struct InUse {
    bool calibrated = false;
    CalibrationModel model;
};

/*
 * The result of a fit as a person reads it: S and O, the design's
 * conditioning, the honest accuracy estimate (leave-one-out with more than
 * nine poses; with nine, the plain statement that they cannot estimate their
 * own accuracy), the six-position baseline, and the change against the
 * calibration in use.  `report` is reportToJson()'s object (or Fit()'s
 * "report").
 */
std::vector<std::string> formatReport(const nlohmann::json& report,
                                      const std::optional<InUse>& inUse);

// A rejection (failureToJson()'s object) as a person reads it.
std::vector<std::string> formatRejection(const nlohmann::json& failure);

// The change against the calibration in use, for --json: {"rms_mg", "max_mg"}.
std::optional<nlohmann::json> changeToJson(const nlohmann::json& report, const InUse& inUse);

} // namespace accel::cli
