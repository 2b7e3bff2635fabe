// SPDX-License-Identifier: LGPL-2.1-or-later
#include "metrics/metrics_text.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "base/number_format.h"
#include "metrics/drift_axes.h"

namespace accel {

namespace {

constexpr size_t kMaxLabelBytes = 128;

// Appends one metric family: its HELP and TYPE, then its samples.
class Family {
public:
    Family(std::string& out, std::string_view name, std::string_view type, std::string_view help)
        : out_(out), name_(name), type_(type), help_(help) {}

    // One sample; `labels` is the already escaped text inside {} or empty.
    // A non-finite value is not written.
    void sample(double value, std::string_view labels = {}) {
        if (!std::isfinite(value))
            return;
        if (!headed_) {
            out_ += "# HELP ";
            out_ += name_;
            out_ += ' ';
            out_ += help_;
            out_ += "\n# TYPE ";
            out_ += name_;
            out_ += ' ';
            out_ += type_;
            out_ += '\n';
            headed_ = true;
        }
        out_ += name_;
        if (!labels.empty()) {
            out_ += '{';
            out_ += labels;
            out_ += '}';
        }
        out_ += ' ';
        appendDouble(out_, value);
        out_ += '\n';
    }

    void sample(const std::optional<double>& value, std::string_view labels = {}) {
        if (value)
            sample(*value, labels);
    }

private:
    std::string& out_;
    std::string_view name_, type_, help_;
    bool headed_ = false;
};

std::string label(std::string_view name, std::string_view value) {
    return std::string(name) + "=\"" + escapeLabelValue(value) + '"';
}

} // namespace

std::string escapeLabelValue(std::string_view value) {
    std::string out;
    for (unsigned char c : value.substr(0, kMaxLabelBytes)) {
        if (c == '\\')
            out += "\\\\";
        else if (c == '"')
            out += "\\\"";
        else if (c == '\n')
            out += "\\n";
        else if (c < 0x20 || c >= 0x7f)
            out += '?';
        else
            out += char(c);
    }
    return out;
}

std::string formatMetrics(const MetricsSnapshot& s) {
    std::string out;
    out.reserve(4096);

    Family(out, "accelcal_start_time_seconds", "gauge",
           "Unix time accelcald started (a change is a restart: changes() or resets() over it)")
        .sample(s.startTimeSec);
    if (s.restarts)
        Family(out, "accelcal_restarts_total", "counter",
               "Times accelcald started again since the system booted (counted in its runtime "
               "directory, /run/accelcal)")
            .sample(double(*s.restarts));

    Family state(out, "accelcal_sensor_state", "gauge",
                 "The sensor's state (Sensor.State): 1 for the current one, 0 for the others");
    const auto& known = kMetricsSensorStates;
    for (std::string_view name : known)
        state.sample(name == s.state ? 1 : 0, label("state", name));
    if (std::find(std::begin(known), std::end(known), s.state) == std::end(known))
        state.sample(1, label("state", s.state));

    Family(out, "accelcal_calibrated", "gauge",
           "1 when a calibration corrects the readings, 0 when they are uncorrected")
        .sample(s.calibrated ? 1 : 0);
    if (s.calibrated) {
        Family(out, "accelcal_calibration_info", "gauge",
               "The calibration in use: its id (as calib-wizard history shows it) and method")
            .sample(1, label("id", s.calibrationId) + ',' + label("method", s.calibrationMethod));
        Family(out, "accelcal_calibration_timestamp_seconds", "gauge",
               "Unix time the calibration in use was made")
            .sample(s.calibratedAtSec);
        if (s.calibratedAtSec)
            Family(out, "accelcal_calibration_age_seconds", "gauge",
                   "Seconds since the calibration in use was made")
                .sample(std::max(0.0, s.nowSec - *s.calibratedAtSec));
    }

    Family(out, "accelcal_temperature_celsius", "gauge", "The sensor die's temperature")
        .sample(s.temperatureC);

    Family(out, "accelcal_drift_rms_meters_per_second_squared", "gauge",
           "The drift watch's estimate: RMS of |a| - g over the board's rests in each "
           "orientation, against the calibration in use")
        .sample(s.driftRmsMps2);
    Family axis(out, "accelcal_drift_axis_meters_per_second_squared", "gauge",
                "The drift watch's estimate along each axis: half the difference of |a| - g on "
                "the axis' + and - faces (one face seen: its own)");
    const auto axes = driftPerAxis(s.rests);
    for (size_t k = 0; k < 3; ++k)
        axis.sample(axes[k], label("axis", std::string(1, char('x' + k))));
    if (s.calibrated) {
        Family(out, "accelcal_drift_bound_meters_per_second_squared", "gauge",
               "The drift watch's bound (drift-bound): above it in 3 or more orientations, "
               "recalibration is advised")
            .sample(s.driftBoundMps2);
        Family(out, "accelcal_drift_orientations", "gauge",
               "Orientations the drift watch's estimate rests on")
            .sample(s.driftOrientations);
        Family(out, "accelcal_recalibration_advised", "gauge",
               "1 once the drift watch advised recalibrating (RecalibrationAdvised), until a new "
               "calibration")
            .sample(s.recalibrationAdvised ? 1 : 0);
    }

    Family(out, "accelcal_clients", "gauge", "Readings-socket clients connected")
        .sample(double(s.clients));
    Family(out, "accelcal_samples_published_total", "counter",
           "Readings sent to the readings socket since accelcald started")
        .sample(double(s.samplesPublished));
    Family(out, "accelcal_samples_dropped_total", "counter",
           "Readings dropped for slow readings-socket clients since accelcald started")
        .sample(double(s.samplesDropped));
    return out;
}

} // namespace accel
