// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/gyro_bias_watch.h"

#include <limits>
#include <numbers>

#include <Eigen/LU>

#include "base/log.h"

namespace accel {

namespace {

constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

// `reading` with its gyro back in the chip's axes: `undo` is (T K)^-1.
Reading inChipAxes(const Reading& reading, const Mat3& undo) {
    Reading out = reading;
    if (out.gyro) {
        const Vec3 w = undo * Vec3((*out.gyro)[0], (*out.gyro)[1], (*out.gyro)[2]);
        out.gyro = std::array<double, 3>{w.x(), w.y(), w.z()};
    }
    return out;
}

} // namespace

GyroBiasWatch::GyroBiasWatch(const CalibrationState& calibration, const DaemonConfig& config,
                             Publish publish)
    : calibration_(calibration), config_(config), publish_(std::move(publish)) {
}

const Vec3* GyroBiasWatch::bias() const {
    if (config_.refineGyroBias && settled_)
        return &*settled_;
    if (const auto& active = calibration_.active(); active && active->gyro)
        return &active->gyro->bias;
    return nullptr;
}

const ThermalDrift* GyroBiasWatch::thermal() const {
    if (const auto& active = calibration_.active(); active && active->gyroThermal)
        return &*active->gyroThermal;
    return nullptr;
}

double GyroBiasWatch::biasTemperatureC() const {
    if (const auto& active = calibration_.active(); active && active->temperatureC)
        return *active->temperatureC;
    return std::numeric_limits<double>::quiet_NaN();
}

void GyroBiasWatch::followThermal() {
    const ThermalDrift* model = thermal();
    estimator_.setThermal(model ? std::optional<ThermalDrift>(*model) : std::nullopt,
                          biasTemperatureC());
    // The rests already seen, referred anew: a settled estimate follows.
    const GyroBiasEstimate& estimate = estimator_.estimate();
    if (settled_ && estimate.settled)
        settled_ = Vec3(estimate.bias[0], estimate.bias[1], estimate.bias[2]);
}

void GyroBiasWatch::follow() {
    followThermal();
    publish();
}

void GyroBiasWatch::endRest() {
    if (estimator_.flush())
        publish();
}

void GyroBiasWatch::watch(std::span<const Reading> readings, const Vec3* applied,
                          const std::optional<Mat3>& appliedAxes) {
    // A device without a gyro (or with it off): nothing to estimate.
    if (readings.empty() || !readings.front().gyro)
        return;
    // T K came last in the correction: undone, the rests are of the chip's
    // own axes, where the bias is (a buffer kept: no allocation per batch).
    if (appliedAxes) {
        const Mat3 undo = appliedAxes->inverse();
        inChipAxes_.clear();
        for (const Reading& reading : readings)
            inChipAxes_.push_back(inChipAxes(reading, undo));
        readings = inChipAxes_;
    }
    // A copy: a rest that settles mid-batch changes what bias() points at.
    std::array<double, 3> subtracted{};
    if (applied)
        subtracted = {applied->x(), applied->y(), applied->z()};
    bool changed = false;
    const ThermalDrift* model = thermal();
    const double biasC = biasTemperatureC();
    for (const Reading& reading : readings) {
        if (!model) {
            changed = estimator_.add(reading, subtracted) || changed;
            continue;
        }
        // What Correction subtracted from this reading: b + d(T) - d(Tb).
        const Vec3 change = model->changeSince(biasC, reading.temperatureC);
        const std::array<double, 3> atT{subtracted[0] + change.x(), subtracted[1] + change.y(),
                                        subtracted[2] + change.z()};
        changed = estimator_.add(reading, atT) || changed;
    }
    if (!changed)
        return;
    const GyroBiasEstimate& estimate = estimator_.estimate();
    const GyroRest& rest = estimator_.last();
    const Vec3 mean = Vec3(rest.mean[0], rest.mean[1], rest.mean[2]) * kDegreesPerRadian;
    log::debug("Gyro rest of {:.1f} s: ({:.4f}, {:.4f}, {:.4f}) deg/s; {} of the last {} rests "
               "agree",
               static_cast<double>(rest.lastNs - rest.firstNs) / 1e9, mean.x(), mean.y(), mean.z(),
               estimate.rests, estimate.kept);
    if (estimate.settled) {
        const Vec3 next(estimate.bias[0], estimate.bias[1], estimate.bias[2]);
        const Vec3 d = next * kDegreesPerRadian;
        if (!settled_)
            log::info("Gyro bias from {} natural rests: ({:.4f}, {:.4f}, {:.4f}) deg/s{}",
                      estimate.rests, d.x(), d.y(), d.z(),
                      config_.refineGyroBias ? "; subtracted from the gyro readings from now on"
                                             : " (refine-gyro-bias is off: not subtracted)");
        else
            log::debug("Gyro bias from {} natural rests: ({:.4f}, {:.4f}, {:.4f}) deg/s",
                       estimate.rests, d.x(), d.y(), d.z());
        settled_ = next;
    }
    publish();
}

void GyroBiasWatch::publish() {
    GyroBiasStatus status;
    if (const Vec3* b = bias()) {
        status.bias = {b->x(), b->y(), b->z()};
        status.source = config_.refineGyroBias && settled_ ? "estimate" : "calibration";
    }
    const GyroBiasEstimate& estimate = estimator_.estimate();
    status.estimate = estimate.bias;
    status.estimateRests = estimate.rests;
    status.thermal = thermal() != nullptr;
    publish_(status);
}

} // namespace accel
