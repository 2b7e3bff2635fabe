// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/drift_watch.h"

#include <algorithm>

#include "base/log.h"
#include "drift/offset_refinement.h"

namespace accel {

DriftWatch::DriftWatch(const CalibrationState& calibration, const DaemonConfig& config, Hooks hooks)
    : calibration_(calibration), config_(config), hooks_(std::move(hooks)) {
}

void DriftWatch::follow(const CalibrationStatus& status) {
    // Every rest so far was judged against the calibration that was: a new
    // one (or none) starts the watch afresh.  A reload may change the bound.
    std::optional<std::string> judged;
    if (status.calibrated)
        judged = status.id;
    if (judged != driftCalibration_ || status.gravity != drift_.options().gravity) {
        DriftOptions options;
        options.gravity = status.gravity;
        drift_ = DriftEstimator(options);
        trail_.clear();
        driftCalibration_ = std::move(judged);
    }
    drift_.setBoundMg(config_.driftBoundMg);
    publish();
}

void DriftWatch::endRest() {
    if (drift_.flush() != DriftEstimator::Event::None)
        publish();
}

void DriftWatch::watch(std::span<const Reading> readings) {
    // Uncalibrated readings are off by tens of mg by design: nothing to watch.
    if (!driftCalibration_)
        return;
    DriftEstimator::Event event = DriftEstimator::Event::None;
    for (const Reading& reading : readings)
        event = std::max(event, drift_.add(reading));
    if (event == DriftEstimator::Event::None)
        return;
    publish();
    if (config_.refineOffset)
        refineOffset();
    if (event == DriftEstimator::Event::Advised) {
        // Once per calibration (the watch says it once): one journal line.
        log::warning("Recalibration advised for calibration {}: {}", *driftCalibration_,
                     drift_.reason());
        hooks_.advise(drift_.reason());
    }
}

void DriftWatch::refineOffset() {
    const std::optional<CalibrationRecord>& active = calibration_.active();
    if (refining_ || !active)
        return;
    RefinementOptions options;
    options.gravity = drift_.options().gravity;
    const auto refined = accel::refineOffset(calibration_.model(), drift_.clusters(), options);
    if (!refined) {
        log::debug("Offset not refined: {}", refined.error());
        return;
    }
    // A new calibration through the normal save path, never an edit of the
    // stored one: S, scale and g stay, O and the record's identity change.
    CalibrationRecord record = *active;
    record.model.O = refined->offset;
    record.method = "offset-refinement";
    record.createdAtUs = currentTimeUs();
    record.id = newCalibrationId();
    record.metrics["refined_before_mg"] = refined->beforeMg;
    record.metrics["refined_held_out_mg"] = refined->heldOutMg;
    record.metrics["refined_orientations"] = refined->orientations;
    record.metrics["refined_still_periods"] = static_cast<double>(refined->stillPeriods);
    const Vec3 from = active->model.O, to = refined->offset;
    log::notice("Offset refined from calibration {}: O ({:.6f}, {:.6f}, {:.6f}) -> ({:.6f}, "
                "{:.6f}, {:.6f}) m/s^2; |a| - g over {} orientations {:.2f} -> {:.2f} mg RMS "
                "(each from a refit without it); saving it as calibration {}",
                active->id, from.x(), from.y(), from.z(), to.x(), to.y(), to.z(),
                refined->orientations, refined->beforeMg, refined->heldOutMg, record.id);
    refining_ = true;
    hooks_.commit(record, [this](Result<void> saved) {
        refining_ = false;
        if (!saved)
            log::warning("The refined offset was not saved: {}", saved.error().message);
    });
}

void DriftWatch::publish() {
    const DriftEstimate& estimate = drift_.estimate();
    DriftStatus status;
    status.driftMg = estimate.rmsMg;
    status.stillPeriods = static_cast<uint32_t>(estimate.stillPeriods);
    status.orientations = estimate.orientations;
    // The readings' clock is CLOCK_REALTIME (stream/protocol.h).
    status.sinceUs = estimate.sinceNs > 0 ? static_cast<uint64_t>(estimate.sinceNs / 1000) : 0;
    status.boundMg = drift_.options().boundMg;
    status.advice = drift_.reason();
    trail_.record(static_cast<uint64_t>(currentTimeUs()), estimate.rmsMg);
    hooks_.publish(status);
}

} // namespace accel
