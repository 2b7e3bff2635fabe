// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "views/status_view.h"

namespace accel::cli {
namespace {

nlohmann::json wizard(const char* state, const char* lastError) {
    return {{"State", state},  {"Pose", 2u},       {"PoseCount", 9u},
            {"Progress", 0.5}, {"Owner", ":1.16"}, {"LastError", lastError}};
}

TEST(StatusView, ARunningSessionShowsItsLastError) {
    const auto lines = describeWizard(wizard("waiting", "pose 2 moved"), "alice (uid 1000)");
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "  Wizard:      waiting, pose 2 of 9, owned by alice (uid 1000)");
    EXPECT_EQ(lines[1], "               last error: pose 2 moved");
}

// Issue 14: after a cancel the error is the past session's, said so, until
// the next session starts (the daemon clears it then).
TEST(StatusView, AnIdleWizardSaysHowTheLastSessionEnded) {
    EXPECT_EQ(describeWizard(wizard("idle", "pose 2 moved"), ""),
              std::vector<std::string>{"  Wizard:      idle; the last session ended after: pose 2 "
                                       "moved"});
    EXPECT_EQ(describeWizard(wizard("idle", ""), ""),
              std::vector<std::string>{"  Wizard:      idle"});
}

TEST(StatusView, JsonIsSnakeCaseWithTheOwnerAsAPerson) {
    const nlohmann::json sensor{
        {"Device", "mpu6050"}, {"State", "streaming"}, {"Scale", 0.000598}, {"Calibrated", false}};
    const auto json = statusToJson(sensor, wizard("waiting", ""), ":1.16", "alice (uid 1000)");
    EXPECT_EQ(json["sensor"]["device"], "mpu6050");
    EXPECT_EQ(json["sensor"]["state"], "streaming");
    EXPECT_EQ(json["wizard"]["pose_count"], 9u);
    EXPECT_EQ(json["wizard"]["owner"]["bus_name"], ":1.16");
    EXPECT_EQ(json["wizard"]["owner"]["description"], "alice (uid 1000)");
    EXPECT_EQ(json["calibration"]["calibrated"], false);
    EXPECT_TRUE(json["drift"]["rms_mg"].is_null());
    EXPECT_TRUE(statusToJson(sensor, wizard("idle", ""), "", "")["wizard"]["owner"].is_null());
}

} // namespace
} // namespace accel::cli
