// SPDX-License-Identifier: LGPL-2.1-or-later
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "commands/options.h"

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
    EXPECT_FALSE(p.options->run.gravity.value);
}

TEST(Options, RunTakesPosesSecondsGravityAndYes) {
    Parsed p = parse({"--bus", "unix:path=/tmp/bus", "run", "--poses", "18", "--seconds", "2.5",
                      "--g", "9.7915", "--yes", "--json", "--export", "/tmp/c.json"});
    ASSERT_TRUE(p.options);
    EXPECT_EQ(p.options->bus, "unix:path=/tmp/bus");
    EXPECT_EQ(p.options->run.poses, 18u);
    EXPECT_DOUBLE_EQ(*p.options->run.seconds, 2.5);
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.value, 9.7915);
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
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.latitudeDeg, 45.5);
    EXPECT_DOUBLE_EQ(*p.options->run.gravity.altitudeM, 300);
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

TEST(Options, AtMostOneSubcommandAndBareIsStatus) {
    Parsed bare = parse({});
    ASSERT_TRUE(bare.options);
    EXPECT_EQ(bare.options->command, Command::Status); // as timedatectl
    Parsed dance = parse({"dance"});
    EXPECT_EQ(dance.options.error(), 2);
    EXPECT_EQ(dance.err, "calib-wizard: unknown command 'dance'; see calib-wizard --help\n");
    EXPECT_EQ(parse({"--bus", "session", "dance"}).options.error(), 2);
    EXPECT_EQ(parse({"export"}).options.error(), 2); // needs PATH
    EXPECT_EQ(parse({"status", "show"}).options.error(), 2);
}

TEST(Options, JsonPrettyOrShortAndBare) {
    EXPECT_EQ(parse({"status", "--json"}).options->jsonFormat, "pretty");
    EXPECT_EQ(parse({"show", "--json=short"}).options->jsonFormat, "short");
    Parsed bare = parse({"--json=short"});
    ASSERT_TRUE(bare.options);
    EXPECT_TRUE(bare.options->json);
    EXPECT_EQ(bare.options->command, Command::Status);
    EXPECT_FALSE(parse({"status"}).options->json);
    EXPECT_EQ(parse({"status", "--json=long"}).options.error(), 2);
    // A flag: it never takes fit's FILE as its value.
    Parsed fit = parse({"fit", "--json", "capture.json"});
    ASSERT_TRUE(fit.options);
    EXPECT_EQ(fit.options->fit.file, "capture.json");
}

TEST(Options, HostAndMachineAreCarriedInTheBus) {
    EXPECT_EQ(parse({"-H", "pi@board", "status"}).options->bus, "@host:pi@board");
    EXPECT_EQ(parse({"-M", "box", "show"}).options->bus, "@machine:box");
    EXPECT_EQ(parse({"-H", "a", "-M", "b"}).options.error(), 2);
    EXPECT_EQ(parse({"-H", "a", "--bus", "session"}).options.error(), 2);
}

TEST(Options, RangesArePrintedAsPeopleWriteThem) {
    Parsed rate = parse({"watch", "--rate", "0"});
    EXPECT_EQ(rate.options.error(), 2);
    EXPECT_NE(rate.err.find("expected more than 0 Hz"), std::string::npos) << rate.err;
    EXPECT_LT(rate.err.size(), 200u) << rate.err; // no 309-digit double
    Parsed seconds = parse({"run", "--seconds", "500"});
    EXPECT_NE(seconds.err.find("expected 1 to 120 s"), std::string::npos) << seconds.err;
    Parsed g = parse({"run", "--g", "1"});
    EXPECT_NE(g.err.find("expected 9.7 to 9.9 m/s^2"), std::string::npos) << g.err;
    for (const Parsed& p : {rate, seconds, g})
        EXPECT_EQ(p.err.find(".."), std::string::npos) << p.err;
}

TEST(Options, HelpShowsDefaultsAndUnits) {
    Parsed run = parse({"run", "--help"});
    EXPECT_NE(run.out.find("1 to 120"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("m/s^2"), std::string::npos);
    EXPECT_NE(run.out.find("9"), std::string::npos);
    EXPECT_NE(run.out.find("--no"), std::string::npos);
    Parsed top = parse({"--help"});
    EXPECT_NE(top.out.find("system"), std::string::npos);
    EXPECT_NE(top.out.find("-H"), std::string::npos);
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
