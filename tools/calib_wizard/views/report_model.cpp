// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/report_model.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "capture/screening.h"
#include "fit/gravity.h"
#include "store/gyro_calibration.h"
#include "views/calibration_view.h"
#include "views/output.h"

namespace accel::cli {

namespace {

// Pose lists and point lists are bounded: a report of a hostile file stays
// a picture, not a gigabyte.
constexpr size_t kMaxPoints = 200;

std::optional<Vec3> vec3(const nlohmann::json& value) {
    if (!value.is_array() || value.size() != 3)
        return std::nullopt;
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!value[i].is_number())
            return std::nullopt;
        v[i] = value[i].get<double>();
    }
    return v.allFinite() ? std::optional(v) : std::nullopt;
}

Vec3 unit(const Vec3& v) {
    const double n = v.norm();
    return n > 0 ? Vec3(v / n) : Vec3(Vec3::UnitZ());
}

std::optional<double> mgField(const nlohmann::json& doc, const char* key, double perUnit) {
    auto it = doc.find(key);
    if (it == doc.end() || !it->is_number() || !std::isfinite(it->get<double>()))
        return std::nullopt;
    return it->get<double>() * perUnit;
}

// One pose from its mean V (m/s^2).
void addPose(ReportData& data, std::string label, const Vec3& v) {
    if (data.poses.size() >= kMaxPoints || !data.model || !(data.gravity > 0))
        return;
    ReportPose pose;
    pose.label = std::move(label);
    pose.beforeMg = (v.norm() - data.gravity) / kMilliG;
    pose.afterMg = (data.model->correct(v).norm() - data.gravity) / kMilliG;
    pose.direction = unit(data.model->correct(v));
    data.poses.push_back(std::move(pose));
}

} // namespace

std::optional<std::string> addCalibrationDocument(ReportData& data, const nlohmann::json& doc) {
    if (!doc.is_object())
        return "not a JSON object";
    // check --json: the calibration scored is inside, the orientations beside it.
    const auto inner = doc.find("calibration");
    const nlohmann::json& cal = inner != doc.end() && inner->is_object() ? *inner : doc;
    const std::optional<CalibrationModel> model = modelFromJson(cal);
    if (!model || !isFinite(*model) || !isSymmetricPositiveDefinite(model->S))
        return "not a calibration (fit, check or show --json output: S and O)";
    data.model = *model;
    data.gravity = field<double>(cal, "g", field<double>(doc, "g", 0));
    data.scale = field<double>(cal, "scale", 0);
    if (!(data.gravity > 1 && data.gravity < 20))
        return "no plausible g in it";
    data.id = field<std::string>(cal, "id", data.id);
    data.method = field<std::string>(cal, "method", data.method);
    data.device = field<std::string>(cal, "device", data.device);
    data.createdAtUs = field<uint64_t>(cal, "calibrated_at_us", data.createdAtUs);
    // Figures: fit's own (m/s^2), or a stored calibration's metrics.
    const auto metrics = cal.find("metrics");
    const nlohmann::json& figures = metrics != cal.end() && metrics->is_object() ? *metrics : cal;
    if (auto loo = mgField(figures, "loo_rms", 1 / kMilliG))
        data.leaveOneOutMg = loo;
    if (auto held = mgField(figures, "held_out_rms", 1 / kMilliG))
        data.heldOutMg = held;
    if (auto poses = doc.find("poses"); poses != doc.end() && poses->is_array() && data.scale > 0)
        for (const auto& pose : *poses)
            if (auto mean =
                    pose.is_object() ? vec3(pose.value("mean", nlohmann::json())) : std::nullopt)
                addPose(data, field<std::string>(pose, "label", ""), *mean * data.scale);
    // fit --gyro: the bias from the recording's rests (gyroResultToJson()).
    if (auto gyro = doc.find("gyro"); gyro != doc.end() && gyro->is_object())
        if (auto bias = vec3(gyro->value("bias", nlohmann::json()));
            bias && bias->cwiseAbs().maxCoeff() <= kMaxGyroBias)
            data.gyro =
                ReportGyro{*bias, vec3(gyro->value("bias_stderr", nlohmann::json())),
                           fmt::format("fit --gyro, {} rests", field<unsigned>(*gyro, "rests", 0))};
    addCheckDocument(data, doc);
    return std::nullopt;
}

void addStoreRecord(ReportData& data, const CalibrationRecord& record) {
    data.model = record.model;
    data.gravity = record.gravity;
    data.scale = record.scale;
    data.id = record.id;
    data.method = record.method;
    data.device = record.device;
    data.createdAtUs = record.createdAtUs > 0 ? uint64_t(record.createdAtUs) : 0;
    const auto figure = [&](const char* key) -> std::optional<double> {
        auto it = record.metrics.find(key);
        if (it == record.metrics.end() || !std::isfinite(it->second))
            return std::nullopt;
        return it->second / kMilliG;
    };
    if (auto loo = figure("loo_rms"))
        data.leaveOneOutMg = loo;
    if (auto held = figure("held_out_rms"))
        data.heldOutMg = held;
    if (record.thermal)
        data.thermal = record.thermal;
    if (record.gyro)
        data.gyro = ReportGyro{record.gyro->bias, record.gyro->biasStderr,
                               fmt::format("the calibration, {} still poses", record.gyro->poses)};
}

void addStoreHistory(ReportData& data, const std::vector<HistoryEntry>& entries) {
    for (const HistoryEntry& entry : entries) {
        if (data.history.size() >= kMaxPoints)
            break;
        const CalibrationRecord& r = entry.record;
        data.history.push_back({r.id, r.method, r.createdAtUs > 0 ? uint64_t(r.createdAtUs) : 0,
                                !data.id.empty() && r.id == data.id});
    }
}

void addGyroProperties(ReportData& data, const nlohmann::json& sensor) {
    const std::string source = field<std::string>(sensor, "GyroBiasSource", "none");
    const auto bias = vec3(sensor.value("GyroBias", nlohmann::json()));
    if (source == "none" || !bias || bias->cwiseAbs().maxCoeff() > kMaxGyroBias)
        return;
    std::string from = "accelcald, the calibration's";
    if (source == "estimate")
        from = fmt::format("accelcald's estimate from {} rests",
                           field<uint32_t>(sensor, "GyroBiasEstimateRests", 0));
    else if (source != "calibration")
        from = "accelcald (" + source.substr(0, 40) + ")";
    data.gyro = ReportGyro{*bias, std::nullopt, std::move(from)};
}

void addCheckDocument(ReportData& data, const nlohmann::json& doc) {
    if (!doc.is_object())
        return;
    if (auto checked = doc.find("orientations"); checked != doc.end() && checked->is_array()) {
        for (const auto& o : *checked) {
            const auto a = o.is_object() ? vec3(o.value("a", nlohmann::json())) : std::nullopt;
            if (!a || data.checked.size() >= kMaxPoints)
                continue;
            data.checked.push_back(
                {field<std::string>(o, "label", ""), field<double>(o, "error_mg", 0), unit(*a)});
        }
        if (auto rms = mgField(doc, "rms_mg", 1))
            data.heldOutMg = rms;
    }
}

void addCapture(ReportData& data, const Capture& capture) {
    // The still window of each pose, as the fit took it; rejected poses
    // (moving, saturated) are not drawn.
    Capture scaled = capture;
    if (!(scaled.scale > 0))
        scaled.scale = data.scale;
    for (const ScreenedPose& pose : screenCapture(scaled, ScreeningOptions{}).accepted)
        addPose(data, pose.label, pose.mean);
}

void addDrift(ReportData& data, const nlohmann::json& drift) {
    if (!drift.is_object())
        return;
    if (auto rms = mgField(drift, "rms_mg", 1))
        data.driftMg = rms;
    data.driftBoundMg = field<double>(drift, "bound_mg", 0);
    data.driftOrientations = field<unsigned>(drift, "orientations", 0);
}

void addDriftTrail(ReportData& data, const std::vector<std::pair<uint64_t, double>>& points,
                   uint64_t nowUs) {
    constexpr size_t kMaxTrail = 1000;
    data.driftTrail.clear();
    for (const auto& [atUs, mg] : points) {
        if (data.driftTrail.size() >= kMaxTrail)
            break;
        if (std::isfinite(mg) && mg >= 0 && atUs > 0 &&
            (data.driftTrail.empty() || atUs >= data.driftTrail.back().first))
            data.driftTrail.emplace_back(atUs, mg);
    }
    data.driftNowUs = data.driftTrail.empty() ? 0 : std::max(nowUs, data.driftTrail.back().first);
}

void addHistory(ReportData& data, const nlohmann::json& history) {
    if (!history.is_array())
        return;
    for (const auto& entry : history) {
        if (!entry.is_object() || data.history.size() >= kMaxPoints)
            continue;
        data.history.push_back(
            {field<std::string>(entry, "id", ""), field<std::string>(entry, "method", ""),
             field<uint64_t>(entry, "calibrated_at_us", 0), field<bool>(entry, "current", false)});
    }
}

std::optional<std::string> addThermalDocument(ReportData& data, const nlohmann::json& doc) {
    const auto drift = doc.is_object() ? doc.find("drift") : doc.end();
    if (!doc.is_object() || drift == doc.end() || !drift->is_object())
        return "not a thermal fit (calib-wizard thermal --json output: \"drift\")";
    ThermalDrift d;
    d.referenceC = field<double>(*drift, "reference_c", NAN);
    d.minC = field<double>(*drift, "min_c", NAN);
    d.maxC = field<double>(*drift, "max_c", NAN);
    const auto axes = drift->find("axes");
    if (!std::isfinite(d.referenceC) || !std::isfinite(d.minC) || !std::isfinite(d.maxC) ||
        !(d.minC < d.maxC) || axes == drift->end() || !axes->is_array() || axes->size() != 3)
        return "the thermal fit has no reference, range or three axes";
    for (size_t a = 0; a < 3; ++a) {
        d.coefficients[a] = {field<double>((*axes)[a], "c1", NAN),
                             field<double>((*axes)[a], "c2", 0)};
        d.degree[a] = field<unsigned>((*axes)[a], "degree", 1);
        if (!std::isfinite(d.coefficients[a][0]) || !std::isfinite(d.coefficients[a][1]))
            return "a thermal coefficient is not a number";
    }
    data.thermal = d;
    return std::nullopt;
}

} // namespace accel::cli
