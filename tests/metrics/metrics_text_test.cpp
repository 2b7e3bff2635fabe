// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "metrics/drift_axes.h"
#include "metrics/metrics_text.h"

namespace accel {
namespace {

MetricsSnapshot calibratedSnapshot() {
    MetricsSnapshot s;
    s.nowSec = 1'700'000'100;
    s.startTimeSec = 1'700'000'000;
    s.state = "streaming";
    s.calibrated = true;
    s.calibrationId = "20261223-abc";
    s.calibrationMethod = "gauss-newton/9";
    s.calibratedAtSec = 1'700'000'040;
    s.temperatureC = 31.5;
    s.driftRmsMps2 = 0.0049;
    s.driftBoundMps2 = 0.00980665;
    s.driftOrientations = 3;
    s.clients = 2;
    s.samplesPublished = 1000;
    s.samplesDropped = 7;
    return s;
}

bool has(const std::string& text, const std::string& line) {
    return text.find(line + "\n") != std::string::npos;
}

TEST(MetricsText, EveryFamilyHasHelpAndTypeBeforeItsSamples) {
    const std::string text = formatMetrics(calibratedSnapshot());
    size_t pos = 0;
    std::string family;
    while (pos < text.size()) {
        const size_t end = text.find('\n', pos);
        ASSERT_NE(end, std::string::npos) << "the last line ends with a newline";
        const std::string line = text.substr(pos, end - pos);
        pos = end + 1;
        if (line.starts_with("# HELP ")) {
            family = line.substr(7, line.find(' ', 7) - 7);
            continue;
        }
        if (line.starts_with("# TYPE ")) {
            EXPECT_TRUE(line.starts_with("# TYPE " + family + " ")) << line;
            continue;
        }
        ASSERT_FALSE(family.empty()) << "a sample before any HELP: " << line;
        EXPECT_TRUE(line.starts_with(family + " ") || line.starts_with(family + "{"))
            << line << " is not of family " << family;
        EXPECT_TRUE(line.starts_with("accelcal_")) << line;
    }
}

TEST(MetricsText, StateAndUnitsAreInTheNames) {
    const std::string text = formatMetrics(calibratedSnapshot());
    EXPECT_TRUE(has(text, "accelcal_calibrated 1"));
    EXPECT_TRUE(has(text, "accelcal_calibration_age_seconds 60"));
    EXPECT_TRUE(has(text, "accelcal_calibration_timestamp_seconds 1700000040"));
    EXPECT_TRUE(
        has(text, "accelcal_calibration_info{id=\"20261223-abc\",method=\"gauss-newton/9\"} 1"));
    EXPECT_TRUE(has(text, "accelcal_temperature_celsius 31.5"));
    EXPECT_TRUE(has(text, "accelcal_drift_rms_meters_per_second_squared 0.0049"));
    EXPECT_TRUE(has(text, "accelcal_drift_bound_meters_per_second_squared 0.00980665"));
    EXPECT_TRUE(has(text, "accelcal_recalibration_advised 0"));
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"streaming\"} 1"));
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"no-device\"} 0"));
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"idle\"} 0"));
    EXPECT_TRUE(has(text, "accelcal_clients 2"));
    EXPECT_TRUE(has(text, "# TYPE accelcal_samples_dropped_total counter"));
    EXPECT_TRUE(has(text, "accelcal_samples_dropped_total 7"));
    EXPECT_TRUE(has(text, "accelcal_start_time_seconds 1.7e+09"));
}

TEST(MetricsText, RestartsAreACounterWhenCounted) {
    MetricsSnapshot s = calibratedSnapshot();
    EXPECT_EQ(formatMetrics(s).find("accelcal_restarts_total"), std::string::npos)
        << "not counted: left out, not 0";
    s.restarts = 3;
    const std::string text = formatMetrics(s);
    EXPECT_TRUE(has(text, "# TYPE accelcal_restarts_total counter"));
    EXPECT_TRUE(has(text, "accelcal_restarts_total 3"));
}

// The textfile collector reads the Prometheus text format (0.0.4), not
// OpenMetrics: a counter's TYPE names the sample itself (x_total), which an
// OpenMetrics file would name x (node exporter 1.5 then serves it untyped,
// without our HELP), and no OpenMetrics-only line (# EOF, # UNIT) claims
// the file is what it is not.  docs/metrics.md, "The format".
TEST(MetricsText, ThePrometheusTextFormatNotOpenMetrics) {
    MetricsSnapshot s = calibratedSnapshot();
    s.restarts = 1;
    const std::string text = formatMetrics(s);
    size_t counters = 0;
    for (size_t pos = text.find("# TYPE "); pos != std::string::npos;
         pos = text.find("# TYPE ", pos + 1)) {
        const std::string line = text.substr(pos, text.find('\n', pos) - pos);
        if (line.ends_with(" counter")) {
            ++counters;
            EXPECT_TRUE(line.ends_with("_total counter")) << line;
        }
    }
    EXPECT_EQ(counters, 3u);
    EXPECT_EQ(text.find("# EOF"), std::string::npos);
    EXPECT_EQ(text.find("# UNIT"), std::string::npos);
    EXPECT_TRUE(text.ends_with("\n"));
}

TEST(MetricsText, UnknownValuesAreLeftOutNotWrittenAsNaN) {
    MetricsSnapshot s;
    s.state = "no-device";
    s.temperatureC = std::numeric_limits<double>::quiet_NaN();
    const std::string text = formatMetrics(s);
    EXPECT_TRUE(has(text, "accelcal_calibrated 0"));
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"no-device\"} 1"));
    for (const char* absent : {"accelcal_calibration_age_seconds", "accelcal_calibration_info",
                               "accelcal_temperature_celsius", "accelcal_drift_rms",
                               "accelcal_recalibration_advised", "nan", "NaN"})
        EXPECT_EQ(text.find(absent), std::string::npos) << absent << " in\n" << text;
}

TEST(MetricsText, AStateOutsideTheListIsWrittenToo) {
    MetricsSnapshot s;
    s.state = "replugging";
    const std::string text = formatMetrics(s);
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"replugging\"} 1"));
    EXPECT_TRUE(has(text, "accelcal_sensor_state{state=\"streaming\"} 0"));
}

TEST(MetricsText, HostileLabelValuesStayOneLabel) {
    MetricsSnapshot s = calibratedSnapshot();
    s.calibrationId = "a\"} 1\nevil_metric 2\n\\";
    s.calibrationMethod = std::string("caf\xc3\xa9\x01", 6) + std::string(300, 'm');
    const std::string text = formatMetrics(s);
    EXPECT_EQ(text.find("\nevil_metric"), std::string::npos) << text;
    EXPECT_NE(text.find("id=\"a\\\"} 1\\nevil_metric 2\\n\\\\\""), std::string::npos) << text;
    EXPECT_NE(text.find("method=\"caf???" + std::string(122, 'm') + "\""), std::string::npos)
        << text;
}

TEST(DriftAxes, HalfTheDifferenceOfTheFacesAndTheScaleCancels) {
    // Offset +2 mm/s^2 along x, a scale error that adds 1 mm/s^2 everywhere.
    const RestError rests[] = {
        {{1, 0, 0}, 0.002 + 0.001},
        {{-1, 0, 0}, -0.002 + 0.001},
        {{0, 0, 1}, 0.0005},
        {{0, 0.7071, 0.7071}, 0.03}, // an edge: no face of any axis
    };
    const auto axes = driftPerAxis(rests);
    ASSERT_TRUE(axes[0]);
    EXPECT_NEAR(*axes[0], 0.002, 1e-12);
    EXPECT_FALSE(axes[1]) << "neither y face seen";
    ASSERT_TRUE(axes[2]);
    EXPECT_NEAR(*axes[2], 0.0005, 1e-12);

    MetricsSnapshot s = calibratedSnapshot();
    s.rests.assign(std::begin(rests), std::end(rests));
    const std::string text = formatMetrics(s);
    EXPECT_TRUE(has(text, "accelcal_drift_axis_meters_per_second_squared{axis=\"x\"} 0.002"))
        << text;
    EXPECT_EQ(text.find("axis=\"y\""), std::string::npos);
}

TEST(DriftAxes, OneFaceSeenIsSignedByTheFace) {
    const RestError rests[] = {{{0, -1, 0}, 0.004}};
    const auto axes = driftPerAxis(rests);
    ASSERT_TRUE(axes[1]);
    EXPECT_DOUBLE_EQ(*axes[1], -0.004);
}

} // namespace
} // namespace accel
