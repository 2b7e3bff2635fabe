// SPDX-License-Identifier: LGPL-2.1-or-later
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "options.h"

namespace accel::cli {
namespace {

struct Parsed {
    std::expected<Options, int> options;
    std::string out, err;
};

Parsed parse(std::vector<std::string> args) {
    args.insert(args.begin(), "calib-wizard");
    std::vector<const char*> argv;
    for (const std::string& a : args)
        argv.push_back(a.c_str());
    std::ostringstream out, err;
    auto options = parseOptions(static_cast<int>(argv.size()), argv.data(), out, err);
    return {options, out.str(), err.str()};
}

TEST(Options, RunDefaultsToNinePosesOnTheSystemBus) {
    Parsed p = parse({"run"});
    ASSERT_TRUE(p.options);
    EXPECT_EQ(p.options->command, Command::Run);
    EXPECT_EQ(p.options->bus, "system");
    EXPECT_EQ(p.options->run.poses, 9u);
    EXPECT_FALSE(p.options->run.yes);
    EXPECT_FALSE(p.options->run.seconds);
    EXPECT_FALSE(p.options->run.gravity.gravity);
}

TEST(Options, RunTakesPosesSecondsGravityAndYes) {
    Parsed p = parse({"--bus", "unix:path=/tmp/bus", "run", "--poses", "18", "--seconds", "2.5",
                      "--g", "9.7915", "--yes", "--json", "--export", "/tmp/c.json"});
    ASSERT_TRUE(p.options);
    EXPECT_EQ(p.options->bus, "unix:path=/tmp/bus");
    EXPECT_EQ(p.options->run.poses, 18u);
    EXPECT_DOUBLE_EQ(*p.options->run.seconds, 2.5);
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.gravity, 9.7915);
    EXPECT_TRUE(p.options->run.yes);
    EXPECT_TRUE(p.options->json);
    EXPECT_EQ(*p.options->run.exportPath, "/tmp/c.json");
}

TEST(Options, RejectsPoseCountsWithoutADesign) {
    Parsed p = parse({"run", "--poses", "10"});
    ASSERT_FALSE(p.options);
    EXPECT_EQ(p.options.error(), 2);
    EXPECT_NE(p.err.find("--poses"), std::string::npos);
}

TEST(Options, GravityOrLocationNotBoth) {
    EXPECT_EQ(parse({"run", "--g", "9.8", "--latitude", "45"}).options.error(), 2);
    EXPECT_EQ(parse({"run", "--altitude", "300"}).options.error(), 2);
    Parsed p = parse({"run", "--latitude", "45.5", "--altitude", "300"});
    ASSERT_TRUE(p.options);
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.latitude, 45.5);
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.altitude, 300);
}

TEST(Options, GravityInGIsATypo) {
    // 1.0 is "one g", not m/s^2: refused rather than calibrating to it.
    EXPECT_EQ(parse({"run", "--g", "1.0"}).options.error(), 2);
    EXPECT_EQ(parse({"fit", "x.json", "--g", "98.1"}).options.error(), 2);
}

TEST(Options, FitNeedsAFile) {
    EXPECT_EQ(parse({"fit"}).options.error(), 2);
    Parsed p = parse({"fit", "capture.json", "--json", "--g", "9.81"});
    ASSERT_TRUE(p.options);
    EXPECT_EQ(p.options->command, Command::Fit);
    EXPECT_EQ(p.options->fit.file, "capture.json");
    EXPECT_TRUE(p.options->json);
}

TEST(Options, WatchCountRateRawSocket) {
    Parsed p = parse({"watch", "--count", "20", "--rate", "10", "--raw", "--socket", "/tmp/s"});
    ASSERT_TRUE(p.options);
    EXPECT_EQ(p.options->command, Command::Watch);
    EXPECT_EQ(p.options->watch.count, 20u);
    EXPECT_DOUBLE_EQ(*p.options->watch.rateHz, 10);
    EXPECT_TRUE(p.options->watch.raw);
    EXPECT_EQ(*p.options->watch.socketPath, "/tmp/s");
    EXPECT_EQ(parse({"watch", "--rate", "-1"}).options.error(), 2);
}

TEST(Options, BusMustBeKnownOrAnAddress) {
    EXPECT_EQ(parse({"--bus", "sytem", "status"}).options.error(), 2);
    EXPECT_TRUE(parse({"--bus", "session", "status"}).options);
}

TEST(Options, ExactlyOneSubcommand) {
    EXPECT_EQ(parse({}).options.error(), 2);
    EXPECT_EQ(parse({"dance"}).options.error(), 2);
    EXPECT_EQ(parse({"export"}).options.error(), 2); // needs PATH
}

TEST(Options, HelpExitsZeroAndListsExitCodes) {
    Parsed p = parse({"--help"});
    ASSERT_FALSE(p.options);
    EXPECT_EQ(p.options.error(), 0);
    EXPECT_NE(p.out.find("3 daemon unreachable"), std::string::npos);
    EXPECT_NE(p.out.find("run"), std::string::npos);
}

} // namespace
} // namespace accel::cli
