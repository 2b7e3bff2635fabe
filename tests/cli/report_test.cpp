// SPDX-License-Identifier: LGPL-2.1-or-later
// calib-wizard report: the data it draws from calib-wizard's own documents,
// and the SVG: one element per pose and orientation, text escaped, nothing
// that runs or fetches.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fit/gravity.h"
#include "views/report_document.h"
#include "views/report_model.h"
#include "views/report_svg.h"

namespace accel::cli {
namespace {

size_t count(const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
        ++n;
    return n;
}

// A fit --json report of an ideal sensor: S = I, O = 0, poses on the sphere
// with 10 mg too much on the first (as counts).
nlohmann::json fitDocument() {
    const double scale = 0.001, g = 9.8;
    nlohmann::json poses = nlohmann::json::array();
    const double dirs[4][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int i = 0; i < 4; ++i) {
        const double m = (g + (i == 0 ? 10 * kMilliG : 0)) / scale;
        poses.push_back({{"label", "pose " + std::to_string(i + 1)},
                         {"mean", {dirs[i][0] * m, dirs[i][1] * m, dirs[i][2] * m}}});
    }
    return {{"status", "ok"}, {"S", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
            {"O", {0, 0, 0}}, {"g", g},
            {"scale", scale}, {"loo_rms", 0.002},
            {"poses", poses}};
}

TEST(ReportModel, PosesFromAFitReportScoredWithItsCalibration) {
    ReportData data;
    ASSERT_FALSE(addCalibrationDocument(data, fitDocument()));
    ASSERT_EQ(data.poses.size(), 4u);
    EXPECT_NEAR(data.poses[0].beforeMg, 10, 1e-6);
    EXPECT_NEAR(data.poses[0].afterMg, 10, 1e-6);
    EXPECT_NEAR(data.poses[1].afterMg, 0, 1e-6);
    EXPECT_NEAR(data.poses[1].direction.y(), -1, 1e-12);
    ASSERT_TRUE(data.leaveOneOutMg);
    EXPECT_NEAR(*data.leaveOneOutMg, 0.002 / kMilliG, 1e-9);
}

TEST(ReportModel, ACheckDocumentGivesItsCalibrationAndCheckedOrientations) {
    nlohmann::json doc = {{"status", "ok"},
                          {"calibration", fitDocument()},
                          {"orientations",
                           {{{"label", "a"}, {"a", {0, 0, 9.8}}, {"error_mg", 0.1}},
                            {{"label", "b"}, {"a", {0, 9.8, 0}}, {"error_mg", -0.2}},
                            {{"label", "bad"}, {"a", {0, "x", 0}}}}},
                          {"rms_mg", 0.16}};
    ReportData data;
    ASSERT_FALSE(addCalibrationDocument(data, doc));
    EXPECT_EQ(data.checked.size(), 2u) << "the malformed one is skipped";
    ASSERT_TRUE(data.heldOutMg);
    EXPECT_DOUBLE_EQ(*data.heldOutMg, 0.16);
    EXPECT_TRUE(addCalibrationDocument(data, {{"S", 1}})) << "not a calibration";
}

TEST(ReportSvg, OneElementPerPoseAndOrientationAndTitlesOnEveryPlot) {
    ReportData data;
    ASSERT_FALSE(addCalibrationDocument(data, fitDocument()));
    data.checked.push_back({"c", 0.1, Vec3::UnitZ()});
    const std::string svg = reportSvg(data);
    EXPECT_EQ(count(svg, "class=\"bar bar-before\""), 4u);
    EXPECT_EQ(count(svg, "class=\"bar bar-after\""), 4u);
    EXPECT_EQ(count(svg, "class=\"point-used\""), 4u);
    EXPECT_EQ(count(svg, "class=\"point-checked\""), 1u);
    EXPECT_EQ(count(svg, "class=\"plot-title\""), 6u);
    EXPECT_EQ(count(svg, "|a| - g (mg)"), 2u);
    EXPECT_NE(svg.find("leave-one-out RMS"), std::string::npos);
}

TEST(ReportSvg, TextFromFilesIsEscapedAndNothingRunsOrFetches) {
    nlohmann::json doc = fitDocument();
    doc["poses"][0]["label"] = "</title><script>alert(1)</script>&\x01";
    doc["id"] = "\xff\xfe<img src=http://example.com/x>";
    ReportData data;
    ASSERT_FALSE(addCalibrationDocument(data, doc));
    for (const std::string& out : {reportSvg(data), reportHtml(data)}) {
        EXPECT_EQ(out.find("<script"), std::string::npos);
        EXPECT_EQ(out.find("<img"), std::string::npos);
        EXPECT_NE(out.find("&lt;/title&gt;&lt;script&gt;alert(1)&lt;/script&gt;&amp;?"),
                  std::string::npos);
        EXPECT_EQ(out.find("\xff"), std::string::npos) << "invalid UTF-8 replaced";
        // The one URL is the SVG namespace, which fetches nothing.
        EXPECT_EQ(count(out, "http"), out.starts_with("<?xml") ? 2u : 1u);
    }
    EXPECT_EQ(svg::xmlText("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac")
        << "valid UTF-8 stays";
}

} // namespace
} // namespace accel::cli
