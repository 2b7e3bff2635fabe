// SPDX-License-Identifier: LGPL-2.1-or-later
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_screen.h"
#include "screen_text.h"

namespace accel::cli {
namespace {

using Clock = std::chrono::steady_clock;

using test::joinedLines;

RunSnapshot waitingFor(unsigned pose) {
    RunSnapshot s;
    s.pose = pose;
    s.poseCount = 9;
    s.state = "waiting";
    s.poseInfo = PoseInfo{"+Z up", "Lay the board flat, chip up.", Vec3(0, 0, 1)};
    s.reading = Vec3(0.5, 0, 9.7);
    return s;
}

TEST(RunScreen, PoseHeaderCarriesTheTargetForScripts) {
    std::string text = joinedLines(renderPoseHeader(1, 9, waitingFor(1).poseInfo.value()));
    EXPECT_NE(text.find("Pose 1 of 9: +Z up"), std::string::npos);
    EXPECT_NE(text.find("gravity along (+0.000, +0.000, +1.000)"), std::string::npos);
    EXPECT_NE(text.find("Lay the board flat, chip up."), std::string::npos);
    EXPECT_NE(text.find("table"), std::string::npos);
}

TEST(RunScreen, ScreenShowsTiltProgressAndKeys) {
    RunSnapshot s = waitingFor(2);
    s.keys = true;
    std::string text = joinedLines(renderScreen(s));
    EXPECT_NE(text.find("Tilt error"), std::string::npos);
    EXPECT_NE(text.find("raise the -X side"), std::string::npos);
    EXPECT_NE(text.find("Enter = capture now"), std::string::npos);
    s.state = "capturing";
    s.progress = 0.5;
    text = joinedLines(renderScreen(s));
    EXPECT_NE(text.find("HOLD STILL"), std::string::npos);
    EXPECT_NE(text.find(" 50%"), std::string::npos);
}

TEST(RunScreen, PlainLogPrintsEachEventOnce) {
    PlainLog log;
    auto t = Clock::now();
    RunSnapshot s = waitingFor(1);
    std::string first = joinedLines(log.update(s, t));
    EXPECT_NE(first.find("Pose 1 of 9"), std::string::npos);
    EXPECT_EQ(joinedLines(log.update(s, t)), ""); // nothing changed

    s.state = "capturing";
    s.progress = 0.3;
    std::string capturing = joinedLines(log.update(s, t));
    EXPECT_NE(capturing.find("Capturing pose 1: hold still"), std::string::npos);
    EXPECT_NE(capturing.find(" 30%"), std::string::npos);
    s.progress = 0.4; // same quarter: not repeated
    EXPECT_EQ(joinedLines(log.update(s, t)), "");

    // Rejected: the same pose is asked for again, and shown again.
    s.state = "waiting";
    s.message = "Pose 1 rejected: moved. Try again";
    std::string again = joinedLines(log.update(s, t));
    EXPECT_NE(again.find("Pose 1 rejected: moved"), std::string::npos);
    EXPECT_NE(again.find("Pose 1 of 9"), std::string::npos);
}

TEST(RunScreen, PlainLogRepeatsTheTiltOnlyWhenItMoved) {
    PlainLog log;
    auto t = Clock::now();
    RunSnapshot s = waitingFor(1);
    EXPECT_NE(joinedLines(log.update(s, t)).find("Tilt error"), std::string::npos);
    EXPECT_EQ(joinedLines(log.update(s, t + std::chrono::seconds(5))).find("Tilt error"),
              std::string::npos);
    s.reading = Vec3(3, 0, 9);
    EXPECT_EQ(joinedLines(log.update(s, t + std::chrono::milliseconds(500))).find("Tilt error"),
              std::string::npos); // too soon
    EXPECT_NE(joinedLines(log.update(s, t + std::chrono::seconds(6))).find("Tilt error"),
              std::string::npos);
}

} // namespace
} // namespace accel::cli
