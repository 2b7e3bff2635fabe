// SPDX-License-Identifier: LGPL-2.1-or-later
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "screen_text.h"
#include "views/run_screen.h"
#include "views/terminal.h"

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
    s.reading = Vec3(5, 0, 8.4); // 31 degrees off: outside the tolerance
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

// The hint says what the wizard will accept: inside the tolerance there is
// nothing to correct (the "raise the +X side" at 1.9 degrees).
TEST(RunScreen, HintRespectsTheTolerance) {
    RunSnapshot s = waitingFor(1);
    const double rad = M_PI / 180;
    s.reading = 9.8 * Vec3(std::sin(1.9 * rad), 0, std::cos(1.9 * rad));
    std::string line = renderLiveLine(s);
    EXPECT_NE(line.find("Tilt error   1.9 degrees, good, hold still"), std::string::npos) << line;
    EXPECT_EQ(line.find("raise"), std::string::npos) << line;
    s.reading = 9.8 * Vec3(std::sin(24 * rad), 0, std::cos(24 * rad));
    EXPECT_NE(renderLiveLine(s).find("good, hold still"), std::string::npos);
    s.reading = 9.8 * Vec3(std::sin(30 * rad), 0, std::cos(30 * rad));
    line = renderLiveLine(s);
    EXPECT_NE(line.find("Tilt error  30.0 degrees, raise the -X side"), std::string::npos) << line;

    // A tilt is taken anywhere on its arc (20-70 degrees from its faces).
    s.poseInfo = PoseInfo{"+X+Y tilt", "", Vec3(1, 1, 0).normalized()};
    s.reading = 9.8 * Vec3(std::cos(25 * rad), std::sin(25 * rad), 0);
    EXPECT_NE(renderLiveLine(s).find("Tilt error  20.0 degrees, good, hold still"),
              std::string::npos)
        << renderLiveLine(s);
    s.reading = 9.8 * Vec3(std::cos(10 * rad), std::sin(10 * rad), 0);
    EXPECT_NE(renderLiveLine(s).find(", raise the"), std::string::npos) << renderLiveLine(s);
}

// Any order: the poses still to do are listed, on the screen (wrapped to
// the width, the title first) and once per change in plain output.
TEST(RunScreen, AnyOrderListsThePosesNotYetCaptured) {
    RunSnapshot s = waitingFor(3);
    s.anyOrder = true;
    s.posesLeft = {"2 -Z up", "3 +X up", "9 +Z+X tilt"};
    EXPECT_EQ(renderPosesLeftLine(s), "Any order: still to do: 2 -Z up, 3 +X up, 9 +Z+X tilt");
    std::vector<std::string> lines = renderScreen(s, TerminalSize{60, 20});
    ASSERT_LE(lines.size(), 19u);
    EXPECT_EQ(lines[0].rfind("calib-wizard  --", 0), 0u);
    const std::string text = joinedLines(lines);
    EXPECT_NE(text.find("Any order: still to do: 2 -Z up, 3 +X up, 9 +Z+X tilt"), std::string::npos)
        << text;
    EXPECT_NE(text.find("Rest the board in any pose still to do"), std::string::npos) << text;
    for (const std::string& line : lines)
        EXPECT_LE(line.size(), 60u) << line;

    PlainLog plain;
    const auto now = Clock::now();
    std::string first = joinedLines(plain.update(s, now));
    EXPECT_NE(first.find("Any order: still to do: 2 -Z up"), std::string::npos) << first;
    EXPECT_EQ(joinedLines(plain.update(s, now)).find("Any order"), std::string::npos);
    s.posesLeft = {"2 -Z up"};
    EXPECT_NE(joinedLines(plain.update(s, now)).find("Any order: still to do: 2 -Z up\n"),
              std::string::npos);
    // Guided: no list.
    s.anyOrder = false;
    EXPECT_EQ(renderPosesLeftLine(s), "");
    EXPECT_EQ(joinedLines(renderScreen(s)).find("Any order"), std::string::npos);
}

// The g in use is on the screen until the first pose is captured.
TEST(RunScreen, GravityStaysInSightUntilTheFirstCapture) {
    RunSnapshot s = waitingFor(1);
    s.gravity = "Gravity: 9.80665 m/s^2, the standard value: none is set with --g, --latitude or "
                "in accelcald.conf.";
    for (TerminalSize size : {TerminalSize{80, 24}, TerminalSize{60, 20}}) {
        std::vector<std::string> lines = renderScreen(s, size);
        EXPECT_LE(lines.size(), size.rows - 1);
        EXPECT_NE(joinedLines(lines).find("Gravity: 9.80665 m/s^2, the standard value"),
                  std::string::npos);
    }
    s.captured = 1;
    EXPECT_EQ(joinedLines(renderScreen(s)).find("Gravity:"), std::string::npos);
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
std::vector<std::string> words(const std::string& text) {
    std::vector<std::string> out;
    size_t pos = 0;
    while ((pos = text.find_first_not_of(' ', pos)) != std::string::npos) {
        size_t end = text.find(' ', pos);
        out.push_back(text.substr(pos, end == std::string::npos ? end : end - pos));
        pos = end;
    }
    return out;
}

TEST(Wrap, BreaksAtSpacesKeepsTheIndentAndNeverSplitsAWord) {
    const std::string text =
        "  Stand the board on its long edge, +Y side down, and lean it against something "
        "heavy so that it cannot slide while it is captured.";
    for (unsigned width : {80u, 60u, 41u, 23u}) {
        std::vector<std::string> lines = wrapText(text, width);
        std::vector<std::string> all;
        for (const std::string& line : lines) {
            EXPECT_LE(line.size(), width) << line;
            EXPECT_TRUE(line.starts_with("  ")) << line;
            for (std::string& w : words(line))
                all.push_back(w);
        }
        EXPECT_EQ(all, words(text)) << width; // the same words, none cut
    }
    EXPECT_EQ(wrapText("short", 60), std::vector<std::string>{"short"});
    // A vector in parentheses stays on one line, for the scripts that read it.
    EXPECT_EQ(wrapText("the gravity along (+0.707, +0.000, +0.707)", 34),
              (std::vector<std::string>{"the gravity", "along (+0.707, +0.000, +0.707)"}));
    // Only a word longer than the line is split.
    EXPECT_EQ(wrapText("abcdefghij", 4), (std::vector<std::string>{"abcd", "efgh", "ij"}));
}

// Every pose of the 9-, 12- and 18-pose designs has an axis or a 45-degree
// edge as its direction: each must fit 80x24 and 60x20 with its title.
TEST(RunScreen, EveryPoseFitsTheTerminalWithItsTitle) {
    const double h = std::sqrt(0.5);
    const Vec3 directions[] = {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0),  Vec3(-1, 0, 0),
                               Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(h, h, 0),  Vec3(h, 0, h),
                               Vec3(0, h, h), Vec3(-h, 0, h), Vec3(0, -h, -h)};
    const TerminalSize sizes[] = {{80, 24}, {60, 20}, {100, 40}};
    for (const TerminalSize& size : sizes) {
        for (const Vec3& d : directions) {
            RunSnapshot s = waitingFor(4);
            s.poseInfo = PoseInfo{"edge",
                                  "Stand the board on its edge, lean it against a wall "
                                  "or a heavy book so that it cannot slide.",
                                  d};
            s.keys = true;
            s.message = "Pose 3 rejected: the board moved during the capture. Try again: hold "
                        "it as drawn and keep it still.";
            std::vector<std::string> lines = renderScreen(s, size);
            EXPECT_LE(lines.size(), size.rows - 1u) << size.columns << "x" << size.rows;
            bool title = false;
            for (const std::string& line : lines) {
                EXPECT_LE(line.size(), size.columns) << line;
                title |= line.starts_with("Pose 4 of 9: edge");
            }
            EXPECT_TRUE(title) << joinedLines(lines);
            std::string text = joinedLines(lines);
            // Scripts (and the tests' person) read the vector on one line.
            bool vector = false;
            for (const std::string& line : lines)
                vector |= line.find("along (") != std::string::npos &&
                          line.find(')') != std::string::npos;
            EXPECT_TRUE(vector) << text;
            EXPECT_NE(text.find("q = quit"), std::string::npos);
            if (size.rows >= 40) { // room: the whole drawing
                EXPECT_NE(text.find("table"), std::string::npos);
            }
        }
    }
}

TEST(RunScreen, ColourOnlyWhenAskedAndNeverCountedAsWidth) {
    RunSnapshot s = waitingFor(1);
    EXPECT_EQ(joinedLines(renderScreen(s, {60, 20}, false)).find('\033'), std::string::npos);
    s.state = "capturing";
    std::string coloured = joinedLines(renderScreen(s, {60, 20}, true));
    EXPECT_NE(coloured.find("\033[1mPose 1 of 9"), std::string::npos);
    EXPECT_NE(coloured.find("\033[32mHOLD STILL"), std::string::npos);
}

TEST(RunScreen, PlainLogOnAShortTerminalKeepsTheTitleOnScreen) {
    PlainLog log;
    log.setRows(20);
    RunSnapshot s = waitingFor(1);
    s.poseInfo->direction = Vec3(1, 0, 0); // an edge: the tallest drawing
    std::vector<std::string> lines = log.update(s, Clock::now());
    EXPECT_LE(lines.size(), 14u) << joinedLines(lines);
    EXPECT_NE(joinedLines(lines).find("Pose 1 of 9"), std::string::npos);
    EXPECT_NE(joinedLines(lines).find("gravity along"), std::string::npos);
}

TEST(RunScreen, TheWarmUpIsShownOnScreenAndSaidOnceInPlainLines) {
    RunSnapshot s = waitingFor(1);
    EXPECT_EQ(renderTemperatureLine(s), ""); // no temperature channel: nothing
    s.temperatureC = 31.44;
    EXPECT_EQ(renderTemperatureLine(s), "Sensor temperature 31.4 degC");
    s.temperatureRate = 0.2;
    EXPECT_EQ(renderTemperatureLine(s), "Sensor temperature 31.4 degC, steady (+0.2 degC/min)");
    s.temperatureRate = 2.35;
    s.warming = true;
    const std::string warning = renderTemperatureLine(s);
    EXPECT_EQ(
        warning.rfind("Still warming up: the sensor is at 31.4 degC and rising 2.4 degC/min", 0),
        0u)
        << warning;
    EXPECT_NE(joinedLines(renderScreen(s)).find("Still warming up"), std::string::npos);

    PlainLog log;
    auto t = Clock::now();
    EXPECT_NE(joinedLines(log.update(s, t)).find("Still warming up"), std::string::npos);
    EXPECT_EQ(joinedLines(log.update(s, t)).find("Still warming up"), std::string::npos);
    s.warming = false;
    s.temperatureRate = 0.1;
    EXPECT_NE(joinedLines(log.update(s, t)).find("warmed up."), std::string::npos);
}

} // namespace accel::cli
