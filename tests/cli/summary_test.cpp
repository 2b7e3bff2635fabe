// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "screen_text.h"
#include "views/calibration_view.h"
#include "views/summary.h"

namespace accel::cli {
namespace {

using test::joinedLines;

nlohmann::json report(size_t poses) {
    nlohmann::json r{{"status", "ok"},
                     {"S", {{1.01, 0.002, 0}, {0.002, 0.99, 0}, {0, 0, 1.0}}},
                     {"O", {0.1, -0.05, 0.2}},
                     {"g", 9.7915},
                     {"g_source", "option"},
                     {"residual_rms", 0.0},
                     {"iterations", 4},
                     {"converged", true},
                     {"conditioning", 13.2},
                     {"six_position_rms", 0.07},
                     {"poses", nlohmann::json::array()}};
    for (size_t i = 0; i < poses; i++)
        r["poses"].push_back({{"pose", i + 1}});
    return r;
}

TEST(Summary, NinePosesSayTheyCannotEstimateTheirAccuracy) {
    std::string text = joinedLines(formatReport(report(9), std::nullopt));
    EXPECT_NE(text.find("Calibration from 9 poses"), std::string::npos);
    EXPECT_NE(text.find("cannot estimate their own"), std::string::npos);
    EXPECT_EQ(text.find("leave-one-out over"), std::string::npos);
    EXPECT_NE(text.find("zero by construction"), std::string::npos);
    EXPECT_NE(text.find("13.2 (good"), std::string::npos);
    EXPECT_NE(text.find("Six-position method"), std::string::npos);
    EXPECT_NE(text.find("7.14 mg RMS"), std::string::npos); // 0.07 m/s^2
    EXPECT_NE(text.find("+1.010000 +0.002000 +0.000000"), std::string::npos);
}

TEST(Summary, MorePosesReportLeaveOneOut) {
    nlohmann::json r = report(18);
    r["loo_rms"] = 0.0098;
    r["loo_max"] = 0.0245;
    std::string text = joinedLines(formatReport(r, std::nullopt));
    EXPECT_NE(text.find("leave-one-out over 18 poses): 1.00 mg RMS, 2.50 mg max"),
              std::string::npos);
    EXPECT_EQ(text.find("cannot estimate"), std::string::npos);
}

TEST(Summary, ComparesAgainstTheCalibrationInUse) {
    nlohmann::json r = report(9);
    InUse same{true, *modelFromJson(r)};
    std::string text = joinedLines(formatReport(r, same));
    EXPECT_NE(text.find("Against the calibration in use: readings change by 0.00 mg RMS"),
              std::string::npos);
    InUse raw;
    text = joinedLines(formatReport(r, raw));
    EXPECT_NE(text.find("Against raw readings"), std::string::npos);
    auto change = changeToJson(r, raw);
    ASSERT_TRUE(change);
    EXPECT_EQ((*change)["against"], "raw");
    EXPECT_GT((*change)["rms_mg"].get<double>(), 10);
}

TEST(Summary, RejectionNamesEachPose) {
    nlohmann::json failure{
        {"status", "rejected"},
        {"reason", "pose 3 moved"},
        {"rejections", {{{"pose", 3}, {"label", "+Y up"}, {"reason", "never still"}}}}};
    std::string text = joinedLines(formatRejection(failure));
    EXPECT_NE(text.find("Calibration rejected: pose 3 moved"), std::string::npos);
    EXPECT_NE(text.find("pose 3 (+Y up): never still"), std::string::npos);
}

TEST(CalibrationView, ModelsFromNestedOrFlatArrays) {
    auto nested = modelFromJson(
        nlohmann::json{{"S", {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}}, {"O", {0.1, 0.2, 0.3}}});
    auto flat =
        modelFromJson(nlohmann::json{{"S", {1, 2, 3, 4, 5, 6, 7, 8, 9}}, {"O", {0.1, 0.2, 0.3}}});
    ASSERT_TRUE(nested);
    ASSERT_TRUE(flat);
    EXPECT_EQ(nested->S, flat->S);
    EXPECT_EQ(nested->S(1, 2), 6);
    EXPECT_EQ(nested->O.z(), 0.3);
    EXPECT_FALSE(modelFromJson(nlohmann::json{{"S", {1, 2}}, {"O", {0, 0, 0}}}));
    EXPECT_FALSE(modelFromArrays({1, 0, 0, 0, 1, 0, 0, 0, NAN}, {0, 0, 0}));
}

TEST(CalibrationView, ChangeIsWhatReadingsSee) {
    CalibrationModel a, b;
    EXPECT_NEAR(compareModels(a, b, 9.8).max, 0, 1e-12);
    // An offset of 0.1 m/s^2 on x shifts every corrected reading by 0.1.
    b.O = Vec3(0.1, 0, 0);
    CalibrationChange c = compareModels(a, b, 9.8);
    EXPECT_NEAR(c.rms, 0.1, 1e-9);
    EXPECT_NEAR(c.max, 0.1, 1e-9);
    // A 1 % scale error on z: up to 1 % of g, where z points along gravity.
    CalibrationModel d;
    d.S(2, 2) = 1.01;
    EXPECT_NEAR(compareModels(a, d, 9.8).max, 9.8 * (1 - 1 / 1.01), 1e-3);
}

} // namespace
} // namespace accel::cli
