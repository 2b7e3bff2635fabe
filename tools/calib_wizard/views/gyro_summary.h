// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace accel::cli {

// The gyroscope's part of `calib-wizard fit --gyro`, from its JSON
// (gyroResultToJson(), capture/gyro_recording.h), or of the live run's Fit
// (gyroRunToJson(), session/gyro_scale.h: the same names): the lines a
// person reads.
std::vector<std::string> formatGyroReport(const nlohmann::json& gyro);

} // namespace accel::cli
