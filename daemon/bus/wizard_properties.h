// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <span>
#include <string>

#include "bus/property_table.h"
#include "wizard/calibration_wizard.h"

namespace accel {

// Everything the Wizard interface's properties show: the session's wizard
// and owner, as read now (for a Get) or as last announced (for the diff).
struct WizardView {
    WizardState state = WizardState::Idle;
    unsigned pose = 0, poseCount = 0;
    double progress = 0;
    std::string owner, lastError;
};

/*
 * The Wizard interface's properties (bus/property_table.h): the table is in
 * wizard_properties.cpp, one row each, in the order of
 * conf/io.accelcal.Calibrator1.xml.
 */
using WizardProperty = PropertyRow<WizardView>;

std::span<const WizardProperty> wizardProperties();

} // namespace accel
