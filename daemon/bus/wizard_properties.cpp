// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/wizard_properties.h"

namespace accel {

namespace {

// One row per property, in the order of conf/io.accelcal.Calibrator1.xml.
// Owner is a bus name and State a fixed word, but they go through
// busSafeText like every string row: the rule is one, not a judgement per
// row.  LastError quotes captures and store errors: text from outside.
const WizardProperty kWizardProperties[] = {
    {"State", "s",
     [](const WizardView& v) { return PropertyValue(busSafeText(wizardStateName(v.state))); }},
    {"Pose", "u", [](const WizardView& v) { return PropertyValue(uint32_t(v.pose)); }},
    {"PoseCount", "u", [](const WizardView& v) { return PropertyValue(uint32_t(v.poseCount)); }},
    {"Progress", "d", [](const WizardView& v) { return PropertyValue(v.progress); }},
    {"Owner", "s", [](const WizardView& v) { return PropertyValue(busSafeText(v.owner)); }},
    {"LastError", "s", [](const WizardView& v) { return PropertyValue(busSafeText(v.lastError)); }},
};

} // namespace

std::span<const WizardProperty> wizardProperties() {
    return kWizardProperties;
}

} // namespace accel
