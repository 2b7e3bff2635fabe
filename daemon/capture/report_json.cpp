// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/calibrate.h"

namespace accel {

namespace {

using nlohmann::json;

json vector(const Vec3& v) {
    return json::array({v[0], v[1], v[2]});
}

json matrix(const Mat3& m) {
    json rows = json::array();
    for (int r = 0; r < 3; ++r)
        rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
    return rows;
}

json rejectionsJson(const std::vector<PoseRejection>& rejections) {
    json out = json::array();
    for (const PoseRejection& r : rejections)
        out.push_back({{"pose", r.pose}, {"label", r.label}, {"reason", r.reason}});
    return out;
}

} // namespace

json modelToJson(const CalibrationModel& model) {
    return {{"S", matrix(model.S)}, {"O", vector(model.O)}};
}

json reportToJson(const CalibrationReport& report) {
    json out = modelToJson(report.fit.model);
    out["status"] = "ok";
    out["scale"] = report.scale;
    out["g"] = report.gravity;
    out["g_source"] = gravitySourceName(report.gravitySource);
    // A static fit sees |a| only: say what frame the corrected readings are in.
    out["frame"] = "sensor axes, up to a small rotation (not aligned to the board)";
    out["residual_rms"] = report.fit.residualRms;
    out["iterations"] = report.fit.iterations;
    out["converged"] = report.fit.converged;
    out["conditioning"] = report.designConditioning;
    out["fit_conditioning"] = report.fit.conditioning;
    out["pose_count"] = report.poses.size();
    out["units"] = captureUnitsName(report.units);
    if (report.countOffset != 0)
        out["count_offset"] = report.countOffset;
    out["distinct"] = report.distinct;
    out["repeats"] = report.repeats;
    setIfPresent(out, "repeat_spread", report.repeatSpread);
    setIfPresent(out, "loo_rms", report.fit.leaveOneOutRms);
    setIfPresent(out, "temperature_c", report.temperatureC);
    setIfPresent(out, "temperature_spread_c", report.temperatureSpreadC);
    setIfPresent(out, "thermal_bias", report.thermalBias);
    setIfPresent(out, "loo_max", report.fit.leaveOneOutMax);
    setIfPresent(out, "loo_expected_rms", report.fit.leaveOneOutExpectedRms);
    if (report.sixPosition) {
        json six = {{"bias", vector(report.sixPosition->bias)},
                    {"scale", vector(report.sixPosition->scale)}};
        if (report.sixPositionRms) {
            six["rms"] = *report.sixPositionRms;
            out["six_position_rms"] = *report.sixPositionRms;
        }
        out["six_position"] = std::move(six);
    }
    json poses = json::array();
    for (const PoseSummary& p : report.poses) {
        json pose = {{"pose", p.pose},
                     {"label", p.label},
                     {"mean", vector(p.meanCounts)},
                     {"std", vector(p.stdCounts)},
                     {"count", p.count},
                     {"dropped", p.dropped},
                     {"total", p.total},
                     {"residual", p.residual},
                     {"repeat_of", p.repeatOf}};
        if (p.dropped > 0)
            pose["dropped_why"] = p.droppedWhy;
        poses.push_back(std::move(pose));
    }
    out["poses"] = std::move(poses);
    out["warnings"] = report.warnings;
    out["rejections"] = rejectionsJson(report.rejections);
    return out;
}

json failureToJson(const CalibrationFailure& failure) {
    return {{"status", "rejected"},
            {"reason", failure.reason},
            {"rejections", rejectionsJson(failure.rejections)}};
}

} // namespace accel
