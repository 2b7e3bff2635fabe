// SPDX-License-Identifier: LGPL-2.1-or-later
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "bus/wizard_properties.h"
#include "property_signatures.h"

namespace accel {
namespace {

TEST(WizardProperties, EachNameOnceWithItsSignaturesType) {
    std::set<std::string> names;
    const WizardView view;
    for (const WizardProperty& p : wizardProperties()) {
        EXPECT_TRUE(names.insert(p.name).second) << p.name;
        EXPECT_EQ(p.read(view).index(), alternativeOf(p.signature)) << p.name;
        EXPECT_EQ(findProperty(wizardProperties(), p.name), &p);
    }
    EXPECT_EQ(names, (std::set<std::string>{"State", "Pose", "PoseCount", "Progress", "Owner",
                                            "LastError"}));
}

TEST(WizardProperties, ChangesAreThoseThatDifferInTableOrder) {
    WizardView before;
    WizardView after = before;
    EXPECT_TRUE(changedProperties(wizardProperties(), before, after).empty());
    after.lastError = "pose 3 moved";
    after.state = WizardState::Capturing;
    const auto changed = changedProperties(wizardProperties(), before, after);
    ASSERT_EQ(changed.size(), 2u);
    EXPECT_STREQ(changed[0], "State");
    EXPECT_STREQ(changed[1], "LastError");
}

// LastError quotes a capture or a store error: text from outside comes out
// unable to drive a terminal, and as UTF-8 that D-Bus accepts.
TEST(WizardProperties, LastErrorIsSafeOnTheBus) {
    WizardView view;
    view.lastError = "capture: label '\x1b[2J' \xff end";
    const WizardProperty* p = findProperty(wizardProperties(), "LastError");
    ASSERT_NE(p, nullptr);
    const std::string shown = std::get<std::string>(p->read(view));
    EXPECT_EQ(shown.find('\x1b'), std::string::npos) << shown;
    EXPECT_NE(shown.find("\\x1b"), std::string::npos) << shown;
    EXPECT_NE(shown.find("\xef\xbf\xbd end"), std::string::npos) << shown;
}

} // namespace
} // namespace accel
