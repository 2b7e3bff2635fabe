// SPDX-License-Identifier: LGPL-2.1-or-later
#include "session/calibration_record.h"

#include <fmt/core.h>

namespace accel {

CalibrationRecord makeCalibrationRecord(const CalibrationReport& report, const std::string& device,
                                        int64_t createdAtUs, std::string id) {
    CalibrationRecord record;
    record.model = report.fit.model;
    record.scale = report.scale;
    record.gravity = report.gravity;
    record.device = device;
    record.method = fmt::format("gauss-newton/{}", report.poses.size());
    record.createdAtUs = createdAtUs;
    record.id = std::move(id);
    record.temperatureC = report.temperatureC;
    record.metrics["residual_rms"] = report.fit.residualRms;
    record.metrics["conditioning"] = report.designConditioning;
    record.metrics["iterations"] = report.fit.iterations;
    if (report.fit.leaveOneOutRms)
        record.metrics["loo_rms"] = *report.fit.leaveOneOutRms;
    if (report.fit.leaveOneOutMax)
        record.metrics["loo_max"] = *report.fit.leaveOneOutMax;
    if (report.fit.leaveOneOutExpectedRms)
        record.metrics["loo_expected_rms"] = *report.fit.leaveOneOutExpectedRms;
    if (report.sixPositionRms)
        record.metrics["six_position_rms"] = *report.sixPositionRms;
    return record;
}

} // namespace accel
