// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "screen_text.h"
#include "views/calibration_view.h"
#include "views/gyro_summary.h"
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

// The live run's gyro (Fit's "gyro", session/gyro_scale.h): the offline
// names, no file units; and one too short to fit, with its verdict alone.
TEST(GyroSummary, TheLiveRunsGyroReadsAsTheRecordingsDoes) {
    nlohmann::json gyro{
        {"bias", {0.01, -0.02, 0.005}},
        {"bias_stderr", {1e-5, 2e-5, 1e-5}},
        {"poses", 9},
        {"rests", 9},
        {"units", "rad/s"},
        {"moves", 8},
        {"moves_dropped", 1},
        {"rotation_deg", {450, 355, 301}},
        {"scale", {0.9858, 1.0123, 1.0150}},
        {"scale_stderr", {7.7e-4, 1e-3, 1.2e-3}},
        {"misalignment", {{1, -0.0008, -0.0092}, {-0.0079, 1, 0.005}, {0, 0.006, 1}}},
        {"misalignment_stderr", {0.001, 0.002, 0.001, 0.002, 0.001, 0.003}},
        {"determined", true},
        {"undetermined", nlohmann::json::array()},
        {"converged", true},
        {"rms_error_deg", 0.016},
        {"rms_error_uncorrected_deg", 1.77},
        {"held_out",
         {{"moves", 8},
          {"folds", 8},
          {"rms_error_deg", 0.05},
          {"rms_error_uncorrected_deg", 1.77}}},
        {"scale_applies", true},
        {"verdict", "applies: on moves it did not use it turns gravity 0.05 "
                    "degrees wrong (RMS), the gyro uncorrected 1.77"},
        {"warnings",
         {"the move from pose 3 (+X up) to pose 4 (-X up) is not "
          "used: it took more than 120 s"}}};
    std::string text = joinedLines(formatGyroReport(gyro));
    EXPECT_NE(text.find("Gyroscope (9 still poses, 8 moves between them used):"), std::string::npos)
        << text;
    EXPECT_NE(text.find("scale        0.98580 1.01230 1.01500"), std::string::npos) << text;
    EXPECT_NE(text.find("on moves not fitted: 0.05 degrees RMS (1.77 uncorrected, 8 moves)"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("scale and misalignment: applies"), std::string::npos) << text;
    EXPECT_NE(text.find("warning: the move from pose 3"), std::string::npos) << text;

    for (const char* key : {"rotation_deg", "scale", "scale_stderr", "misalignment",
                            "misalignment_stderr", "determined", "undetermined", "converged",
                            "rms_error_deg", "rms_error_uncorrected_deg", "held_out"})
        gyro.erase(key);
    gyro["moves"] = 4;
    gyro["verdict"] = "not applied: 4 moves between rests; the gyroscope's nine parameters need "
                      "at least 6";
    text = joinedLines(formatGyroReport(gyro));
    EXPECT_NE(text.find("scale and misalignment: not applied: 4 moves"), std::string::npos) << text;
    EXPECT_EQ(text.find("misalignment   "), std::string::npos) << text;
}

} // namespace
} // namespace accel::cli
