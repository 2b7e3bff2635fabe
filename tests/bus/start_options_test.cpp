// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bus/start_options.h"

namespace accel {
namespace {

OptionValue u(uint64_t v) {
    return {"u", v};
}
OptionValue d(double v) {
    return {"d", v};
}
OptionValue s(std::string v) {
    return {"s", std::move(v)};
}
OptionValue b(bool v) {
    return {"b", v};
}

// The message must name the option, so that a person knows what to fix.
void expectInvalid(const OptionMap& options, const std::string& mentions) {
    Result<StartRequest> r = parseStartOptions(options);
    ASSERT_FALSE(r.has_value()) << "accepted, expected an error mentioning " << mentions;
    EXPECT_EQ(r.error().kind, ErrorKind::InvalidArgs);
    EXPECT_NE(r.error().message.find(mentions), std::string::npos) << r.error().message;
}

TEST(StartOptions, DefaultsToNinePosesWhenEmpty) {
    Result<StartRequest> r = parseStartOptions({});
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->poses, 9u);
    EXPECT_FALSE(r->secondsPerPose);
    EXPECT_FALSE(r->gravity.given());
    EXPECT_FALSE(r->autoCapture);
}

TEST(StartOptions, AcceptsEveryOptionInRange) {
    Result<StartRequest> r = parseStartOptions(
        {{"poses", u(12)}, {"seconds", d(2.5)}, {"g", d(9.7915)}, {"auto", b(false)}});
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->poses, 12u);
    EXPECT_DOUBLE_EQ(*r->secondsPerPose, 2.5);
    EXPECT_DOUBLE_EQ(*r->gravity.value, 9.7915);
    EXPECT_FALSE(*r->autoCapture);

    r = parseStartOptions({{"poses", u(18)}, {"latitude", d(48.1)}, {"altitude", d(520)}});
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(r->poses, 18u);
    EXPECT_DOUBLE_EQ(*r->gravity.latitudeDeg, 48.1);
    EXPECT_DOUBLE_EQ(*r->gravity.altitudeM, 520);
}

TEST(StartOptions, OrderIsGuidedByDefaultOrAny) {
    EXPECT_FALSE(parseStartOptions({})->anyOrder);
    EXPECT_FALSE(parseStartOptions({{"order", s("guided")}})->anyOrder);
    EXPECT_TRUE(parseStartOptions({{"order", s("any")}})->anyOrder);
    expectInvalid({{"order", s("random")}},
                  "Option 'order' must be 'guided' or 'any', not 'random'");
    expectInvalid({{"order", b(true)}}, "Option 'order' must be a string (s), not 'b'");
    // What is echoed is escaped and bounded.
    expectInvalid({{"order", s("\x1b[2J" + std::string(300, 'a'))}}, "not '\\x1b[2J");
    Result<StartRequest> r = parseStartOptions({{"order", s(std::string(300, 'a'))}});
    ASSERT_FALSE(r);
    EXPECT_LT(r.error().message.size(), 150u);
}

TEST(StartOptions, AcceptsIntegersWhereNumbersAreExpected) {
    Result<StartRequest> r =
        parseStartOptions({{"poses", {"i", int64_t(9)}}, {"seconds", {"u", uint64_t(5)}}});
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_DOUBLE_EQ(*r->secondsPerPose, 5.0);
}

TEST(StartOptions, RejectsUnsupportedPoseCounts) {
    expectInvalid({{"poses", u(7)}}, "'poses'");
    expectInvalid({{"poses", u(0)}}, "'poses'");
    expectInvalid({{"poses", {"i", int64_t(-9)}}}, "'poses'");
    expectInvalid({{"poses", u(uint64_t(1) << 40)}}, "'poses'");
}

TEST(StartOptions, RejectsWrongTypesNamingTheOption) {
    expectInvalid({{"poses", s("nine")}}, "'poses'");
    expectInvalid({{"poses", d(9.0)}}, "'poses'");
    expectInvalid({{"seconds", s("3")}}, "'seconds'");
    expectInvalid({{"g", b(true)}}, "'g'");
    expectInvalid({{"auto", u(1)}}, "'auto'");
    expectInvalid({{"latitude", {"as", std::monostate{}}}}, "'latitude'");
}

TEST(StartOptions, RejectsValuesOutOfRange) {
    expectInvalid({{"seconds", d(0)}}, "'seconds'");
    // Shorter than the still window Fit needs: every pose would be rejected.
    expectInvalid({{"seconds", d(0.5)}}, "'seconds'");
    expectInvalid({{"seconds", d(1e6)}}, "'seconds'");
    expectInvalid({{"seconds", d(std::nan(""))}}, "'seconds'");
    expectInvalid({{"g", d(1.62)}}, "'g'");
    expectInvalid({{"g", d(std::numeric_limits<double>::infinity())}}, "'g'");
    expectInvalid({{"latitude", d(91)}}, "'latitude'");
    expectInvalid({{"latitude", d(10)}, {"altitude", d(-20000)}}, "'altitude'");
}

TEST(StartOptions, RejectsUnknownAndContradictoryOptions) {
    expectInvalid({{"pose", u(9)}}, "'pose'");
    expectInvalid({{"g", d(9.81)}, {"latitude", d(45)}}, "'g'");
    expectInvalid({{"altitude", d(100)}}, "'latitude'");
}

} // namespace
} // namespace accel
