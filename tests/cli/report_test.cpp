// SPDX-License-Identifier: LGPL-2.1-or-later
// calib-wizard report: the data it draws from calib-wizard's own documents,
// and the SVG: one element per pose and orientation, text escaped, nothing
// that runs or fetches.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fit/gravity.h"
#include "store/calibration_store.h"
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
    EXPECT_EQ(count(svg, "class=\"plot-title\""), 7u);
    EXPECT_EQ(count(svg, "|a| - g (mg)"), 2u);
    EXPECT_NE(svg.find("leave-one-out RMS"), std::string::npos);
}

// A store file's text as accelcald writes it (its own formatter), with a
// thermal model and the gyro's bias: format accelcal-calibration/2.
std::string storeText() {
    CalibrationRecord r;
    r.model.S = Mat3::Identity() * 1.001;
    r.model.O = Vec3(0.05, -0.1, 0.2);
    r.scale = 0.000598;
    r.gravity = 9.80665;
    r.device = "mpu6050";
    r.method = "gauss-newton/12";
    r.createdAtUs = 1797071821123456;
    r.id = "0123456789abcdef0123456789abcdef";
    r.metrics = {{"residual_rms", 0.0012}, {"loo_rms", 0.00098}};
    ThermalDrift t;
    t.referenceC = 30;
    t.minC = 25;
    t.maxC = 40;
    t.coefficients = {{{0.001, 0}, {-0.0005, 0}, {0.002, 0}}};
    r.thermal = t;
    r.gyro = GyroCalibration{Vec3(0.0261, -0.0402, 0.0139), Vec3(4e-5, 3e-5, 5e-5), 9};
    return formatCalibration(r);
}

TEST(ReportModel, AStoreFileGivesItsCalibrationThermalModelAndGyroBias) {
    Result<CalibrationRecord> record = parseCalibration(storeText());
    ASSERT_TRUE(record) << record.error().message;
    ReportData data;
    addStoreRecord(data, *record);
    ASSERT_TRUE(data.model);
    EXPECT_EQ(data.model->O, Vec3(0.05, -0.1, 0.2));
    EXPECT_EQ(data.id, "0123456789abcdef0123456789abcdef");
    EXPECT_EQ(data.method, "gauss-newton/12");
    EXPECT_DOUBLE_EQ(data.gravity, 9.80665);
    ASSERT_TRUE(data.leaveOneOutMg);
    EXPECT_NEAR(*data.leaveOneOutMg, 0.00098 / kMilliG, 1e-9);
    ASSERT_TRUE(data.thermal);
    EXPECT_EQ(data.thermal->maxC, 40);
    ASSERT_TRUE(data.gyro);
    EXPECT_EQ(data.gyro->biasRadS, Vec3(0.0261, -0.0402, 0.0139));
    EXPECT_NE(data.gyro->from.find("9 still poses"), std::string::npos);

    const std::string svg = reportSvg(data);
    EXPECT_EQ(count(svg, "class=\"bar bar-gyro\""), 3u);
    EXPECT_EQ(count(svg, "class=\"gyro-whisker\""), 9u) << "+-2 stderr, with caps";
    EXPECT_NE(svg.find("Gyro bias: zero-rate output per axis"), std::string::npos);
    EXPECT_NE(svg.find("bias (°/s)"), std::string::npos);
    EXPECT_NE(svg.find(">+1.50<"), std::string::npos) << "0.0261 rad/s in deg/s";
    EXPECT_NE(svg.find(">-2.30<"), std::string::npos);
    EXPECT_NE(svg.find("+0.02610 -0.04020 +0.01390 rad/s"), std::string::npos);
    EXPECT_EQ(count(svg, "class=\"thermal-measured\""), 3u);
}

TEST(ReportModel, TheHistoryBesideAStoreMarksTheCalibrationInUse) {
    Result<CalibrationRecord> record = parseCalibration(storeText());
    ASSERT_TRUE(record) << record.error().message;
    ReportData data;
    addStoreRecord(data, *record);
    CalibrationRecord older = *record;
    older.id = "older";
    older.createdAtUs -= 1'000'000;
    addStoreHistory(data, {{*record, "history.a.conf"}, {older, "history.b.conf"}});
    ASSERT_EQ(data.history.size(), 2u);
    EXPECT_TRUE(data.history[0].current);
    EXPECT_FALSE(data.history[1].current);
    EXPECT_EQ(count(reportSvg(data), "class=\"history current\""), 1u);
}

TEST(ReportModel, TheGyroBiasFromFitGyroAndFromTheDaemon) {
    nlohmann::json doc = fitDocument();
    doc["gyro"] = {{"units", "rad/s"},
                   {"bias", {0.01, 0.02, -0.03}},
                   {"bias_stderr", {1e-4, 1e-4, 1e-4}},
                   {"rests", 7}};
    ReportData fit;
    ASSERT_FALSE(addCalibrationDocument(fit, doc));
    ASSERT_TRUE(fit.gyro);
    EXPECT_EQ(fit.gyro->biasRadS, Vec3(0.01, 0.02, -0.03));
    EXPECT_TRUE(fit.gyro->stderrRadS);
    doc["gyro"]["bias"] = {1e3, 0, 0}; // beyond any gyro: not drawn
    ReportData absurd;
    ASSERT_FALSE(addCalibrationDocument(absurd, doc));
    EXPECT_FALSE(absurd.gyro);

    ReportData none;
    addGyroProperties(none, {{"GyroBias", {0, 0, 0}}, {"GyroBiasSource", "none"}});
    EXPECT_FALSE(none.gyro) << "no bias subtracted: nothing to draw";
    addGyroProperties(none, nlohmann::json::object()); // an accelcald without the properties
    EXPECT_FALSE(none.gyro);
    EXPECT_NE(reportSvg(none).find("No gyro bias"), std::string::npos);
    ReportData daemon;
    addGyroProperties(daemon, {{"GyroBias", {0.001, 0.002, 0.003}},
                               {"GyroBiasSource", "estimate"},
                               {"GyroBiasEstimateRests", 4}});
    ASSERT_TRUE(daemon.gyro);
    EXPECT_FALSE(daemon.gyro->stderrRadS);
    EXPECT_EQ(daemon.gyro->from, "accelcald's estimate from 4 rests");
    EXPECT_EQ(count(reportSvg(daemon), "class=\"gyro-whisker\""), 0u);
}

TEST(ReportSvg, TheDriftWatchOverTimeAgainstItsBound) {
    ReportData data;
    ASSERT_FALSE(addCalibrationDocument(data, fitDocument()));
    addDrift(data, {{"rms_mg", 1.4}, {"bound_mg", 1.0}, {"orientations", 3}});
    const uint64_t t0 = 1797071821000000, minute = 60'000'000;
    addDriftTrail(data,
                  {{t0, 0.3},
                   {t0 + minute, 0.6},
                   {t0 + 2 * minute, NAN}, // not a value: dropped
                   {t0 + 30'000'000, 0.9}, // back in time: dropped
                   {t0 + 3 * minute, 1.4}},
                  t0 + 10 * minute);
    ASSERT_EQ(data.driftTrail.size(), 3u);
    EXPECT_EQ(data.driftNowUs, t0 + 10 * minute);
    const std::string svg = reportSvg(data);
    EXPECT_EQ(count(svg, "class=\"drift-point\""), 3u);
    EXPECT_EQ(count(svg, "class=\"point-over\""), 1u) << "1.4 mg is above the bound";
    EXPECT_EQ(count(svg, "class=\"point-under\""), 2u);
    EXPECT_EQ(count(svg, "class=\"drift-trail\""), 1u);
    EXPECT_NE(svg.find("Drift watch over time"), std::string::npos);
    EXPECT_NE(svg.find("minutes before the report"), std::string::npos);
    EXPECT_NE(svg.find("bound 1.00 mg"), std::string::npos);
    EXPECT_EQ(count(svg, "class=\"plot-title\""), 7u);
    EXPECT_EQ(count(svg, "bar-drift"), 0u) << "the trail replaces the bar";

    ReportData now; // no trail (an older accelcald): the current value as a bar
    addDrift(now, {{"rms_mg", 0.5}, {"bound_mg", 1.0}, {"orientations", 2}});
    addDriftTrail(now, {}, t0);
    EXPECT_EQ(count(reportSvg(now), "class=\"bar bar-drift\""), 1u);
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
