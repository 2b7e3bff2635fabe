// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace accel::cli {

/*
 * status: from the Sensor (`s`) and Wizard (`w`) properties as GetAll gives
 * them, and the owner's unique name with how people know it.
 */
// The one schema (docs/json.md): sensor, calibration, wizard.
nlohmann::json statusToJson(const nlohmann::json& s, const nlohmann::json& w,
                            const std::string& owner, const std::string& ownerText);
// The wizard's lines: its state, pose and owner, and its last error (after
// the session ended: what it ended after, until the next one starts).
std::vector<std::string> describeWizard(const nlohmann::json& w, const std::string& owner);

} // namespace accel::cli
