// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/calibration_view.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>
#include <fmt/format.h>

#include "views/output.h"

namespace accel::cli {

std::vector<std::string> formatModel(const CalibrationModel& model) {
    std::vector<std::string> lines;
    for (int i = 0; i < 3; i++)
        lines.push_back(fmt::format("  {} [ {:+.6f} {:+.6f} {:+.6f} ]", i == 0 ? "S =" : "   ",
                                    model.S(i, 0), model.S(i, 1), model.S(i, 2)));
    lines.push_back(fmt::format("  O = [ {:+.6f} {:+.6f} {:+.6f} ] m/s^2  ({:+.1f}, {:+.1f}, "
                                "{:+.1f} mg)",
                                model.O.x(), model.O.y(), model.O.z(), model.O.x() / kMilliG,
                                model.O.y() / kMilliG, model.O.z() / kMilliG));
    return lines;
}

std::optional<CalibrationModel> modelFromJson(const nlohmann::json& object) {
    if (!object.is_object() || !object.contains("S") || !object.contains("O"))
        return std::nullopt;
    const nlohmann::json& s = object["S"];
    const nlohmann::json& o = object["O"];
    std::vector<double> flat;
    if (s.is_array() && s.size() == 3 && s[0].is_array()) {
        for (const auto& row : s) {
            if (!row.is_array() || row.size() != 3)
                return std::nullopt;
            for (const auto& v : row)
                flat.push_back(v.is_number() ? v.get<double>() : NAN);
        }
    } else if (s.is_array()) {
        for (const auto& v : s)
            flat.push_back(v.is_number() ? v.get<double>() : NAN);
    }
    std::vector<double> offset;
    if (o.is_array())
        for (const auto& v : o)
            offset.push_back(v.is_number() ? v.get<double>() : NAN);
    return modelFromArrays(flat, offset);
}

std::optional<CalibrationModel> modelFromArrays(const std::vector<double>& matrix,
                                                const std::vector<double>& offset) {
    if (matrix.size() != 9 || offset.size() != 3)
        return std::nullopt;
    CalibrationModel model;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            model.S(i, j) = matrix[static_cast<size_t>(i * 3 + j)];
        model.O[i] = offset[static_cast<size_t>(i)];
    }
    if (!model.S.allFinite() || !model.O.allFinite())
        return std::nullopt;
    return model;
}

CalibrationChange compareModels(const CalibrationModel& before, const CalibrationModel& after,
                                double gravity) {
    // A Fibonacci sphere: evenly spread directions, deterministic.
    constexpr int kDirections = 500;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    Mat3 inverse = after.S.inverse();
    double sum = 0, max = 0;
    for (int k = 0; k < kDirections; k++) {
        double z = 1.0 - 2.0 * (k + 0.5) / kDirections;
        double r = std::sqrt(1.0 - z * z);
        Vec3 a(r * std::cos(golden * k), r * std::sin(golden * k), z);
        a *= gravity;
        Vec3 raw = inverse * a + after.O; // the reading that `after` turns into a
        double d = (before.correct(raw) - a).norm();
        sum += d * d;
        max = std::max(max, d);
    }
    return {std::sqrt(sum / kDirections), max};
}

nlohmann::json calibrationFields(const CalibrationModel& model, double gravity, double scale) {
    nlohmann::json out = modelToJson(model);
    out["g"] = gravity;
    out["scale"] = scale;
    return out;
}

nlohmann::json calibrationToJson(const CalibrationSummary& c) {
    nlohmann::json out = c.model ? calibrationFields(*c.model, c.gravity, c.scale)
                                 : nlohmann::json{{"g", c.gravity}, {"scale", c.scale}};
    out["calibrated"] = c.calibrated;
    out["id"] = c.id;
    out["device"] = c.device;
    out["calibrated_at"] = formatIsoTimestampUs(c.createdAtUs);
    out["calibrated_at_us"] = c.createdAtUs;
    if (!c.method.empty())
        out["method"] = c.method;
    if (!c.metrics.empty())
        out["metrics"] = c.metrics;
    setIfPresent(out, "temperature_c", c.temperatureC);
    if (!c.error.empty())
        out["error"] = c.error;
    return out;
}

namespace {

// Where the Sensor's properties and a ListHistory entry keep what both say
// of a calibration: the same record under the bus's names or the entry's.
struct CalibrationRecordKeys {
    const char* id;
    const char* device;
    const char* createdAtUs;
    const char* scale;
    const char* gravity;
    const char* matrix;
    const char* offset;
};

CalibrationSummary calibrationRecord(const nlohmann::json& j, const CalibrationRecordKeys& k) {
    CalibrationSummary c;
    c.id = field<std::string>(j, k.id, "");
    c.device = field<std::string>(j, k.device, "");
    c.createdAtUs = field<uint64_t>(j, k.createdAtUs, 0);
    c.scale = field<double>(j, k.scale, 0);
    c.gravity = field<double>(j, k.gravity, 0);
    c.model = modelFromArrays(jsonNumbers(j, k.matrix), jsonNumbers(j, k.offset));
    return c;
}

} // namespace

CalibrationSummary calibrationFromSensor(const nlohmann::json& s) {
    CalibrationSummary c = calibrationRecord(
        s, {"CalibrationId", "Device", "CalibratedAt", "Scale", "Gravity", "Matrix", "Offset"});
    c.calibrated = field<bool>(s, "Calibrated", false);
    c.error = field<std::string>(s, "CalibrationError", "");
    return c;
}

CalibrationSummary calibrationFromHistoryEntry(const nlohmann::json& e) {
    CalibrationSummary c =
        calibrationRecord(e, {"id", "device", "created", "scale", "gravity", "matrix", "offset"});
    c.calibrated = true;
    c.method = field<std::string>(e, "method", "");
    if (auto it = e.find("temperature"); it != e.end() && it->is_number())
        c.temperatureC = it->get<double>();
    if (auto it = e.find("metrics"); it != e.end() && it->is_object())
        for (const auto& [name, value] : it->items())
            if (value.is_number())
                c.metrics[name] = value;
    return c;
}

std::vector<double> jsonNumbers(const nlohmann::json& object, const char* key) {
    std::vector<double> values;
    if (auto it = object.find(key); it != object.end() && it->is_array())
        for (const auto& v : *it)
            if (v.is_number())
                values.push_back(v.get<double>());
    return values;
}

} // namespace accel::cli
