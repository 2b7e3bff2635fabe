// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/calibration_state.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include "base/log.h"
#include "base/unique_fd.h"

namespace accel {

namespace {

std::string directoryOf(const std::string& path) {
    size_t slash = path.rfind('/');
    if (slash == std::string::npos)
        return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

} // namespace

CalibrationState::CalibrationState(std::string path) : path_(std::move(path)) {
}

void CalibrationState::load() {
    stored_.reset();
    loadError_.clear();
    Result<CalibrationRecord> record = loadCalibration(path_);
    if (record) {
        stored_ = std::move(*record);
        log::info("Loaded calibration {} from {} (made {})", stored_->id, path_,
                  formatTimestampUs(stored_->createdAtUs));
        if (!stored_->thermalRefused.empty())
            log::warning("Not applying the thermal model stored with calibration {}: {}",
                         stored_->id, stored_->thermalRefused);
        if (!stored_->gyroThermalRefused.empty())
            log::warning("Not applying the gyro's thermal model stored with calibration {}: {}",
                         stored_->id, stored_->gyroThermalRefused);
    } else if (record.error().code == -ENOENT) {
        log::notice("No calibration in {}: readings are uncalibrated (identity)", path_);
    } else {
        loadError_ = fmt::format("{}: {}", path_, record.error().message);
        log::error("Ignoring the calibration store: {}; readings are uncalibrated, the file is "
                   "left as it is",
                   loadError_);
    }
    reevaluate();
}

void CalibrationState::setDeviceScale(std::optional<double> scale) {
    if (scale == deviceScale_)
        return;
    deviceScale_ = scale;
    reevaluate();
}

void CalibrationState::setDeviceRegisters(std::optional<OffsetRegisters> registers,
                                          std::optional<OffsetRegisters> factory) {
    if (registers == deviceRegisters_ && factory == factoryRegisters_)
        return;
    deviceRegisters_ = registers;
    factoryRegisters_ = factory;
    reevaluate();
}

void CalibrationState::reevaluate() {
    active_.reset();
    error_ = loadError_;
    if (stored_) {
        // Without a device yet there is no scale to compare with; the store
        // is trusted until one shows up.
        Result<void> valid = validateCalibration(*stored_, deviceScale_);
        if (valid && stored_->hardwareOffsets && !deviceRegisters_ && deviceScale_)
            valid = fail(-ENOTSUP, "it moved part of the offset into the chip's offset "
                                   "registers, and the device's in_accel_*_calibbias cannot "
                                   "be read");
        if (valid) {
            active_ = stored_;
        } else {
            error_ = fmt::format("{}: {}", path_, valid.error().message);
            log::error("Ignoring the stored calibration: {}", error_);
        }
    }
    model_ = active_ ? active_->model : CalibrationModel{};
    const std::optional<OffsetRegisters> madeAt =
        !active_                   ? std::nullopt
        : active_->hardwareOffsets ? std::optional(active_->hardwareOffsets->written)
                                   : factoryRegisters_;
    if (madeAt && deviceRegisters_)
        model_.O = offsetAtRegisters(active_->model.O, active_->scale, *madeAt, *deviceRegisters_);
}

Result<void> CalibrationState::check(const CalibrationRecord& record) const {
    if (Result<void> valid = validateCalibration(record, deviceScale_); !valid)
        return fail(valid.error(), "Failed to save the calibration");
    return {};
}

Result<void> CalibrationState::writeStore(const std::string& path,
                                          const CalibrationRecord& record) {
    if (Result<void> saved = saveCalibration(path, record); !saved)
        return fail(saved.error(), fmt::format("Failed to save the calibration to {}", path));
    return {};
}

Result<void> CalibrationState::removeStore(const std::string& path) {
    // Durably: the directory is synced, so the removal survives a crash.
    // A store that is already gone is fine.
    if (::unlink(path.c_str()) < 0 && errno != ENOENT)
        return fail(-errno, fmt::format("Failed to reset the calibration: removing {}: {}", path,
                                        strerror(errno)));
    UniqueFd dir(::open(directoryOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (dir && ::fsync(dir.get()) < 0)
        log::warning("Failed to sync the directory of {}: {}, ignoring", path, strerror(errno));
    return {};
}

Result<void> CalibrationState::replaceStore(const std::string& path, unsigned historyLimit,
                                            const std::optional<CalibrationRecord>& previous,
                                            const CalibrationRecord& next) {
    const std::string directory = directoryOf(path);
    if (previous && previous->id != next.id) {
        if (Result<void> kept = addToHistory(directory, *previous, historyLimit, previous->id);
            !kept)
            return fail(kept.error(),
                        fmt::format("Failed to save the calibration to {} (the calibration in "
                                    "use, {}, could not be kept for a restore)",
                                    path, previous->id));
    }
    if (Result<void> written = writeStore(path, next); !written)
        return written;
    if (Result<void> kept = addToHistory(directory, next, historyLimit, next.id); !kept)
        log::warning("{}; it is kept once it is replaced", kept.error().message);
    return {};
}

Result<void>
CalibrationState::removeStoreKeeping(const std::string& path, unsigned historyLimit,
                                     const std::optional<CalibrationRecord>& previous) {
    if (previous) {
        if (Result<void> kept = addToHistory(directoryOf(path), *previous, historyLimit, ""); !kept)
            return fail(kept.error(), fmt::format("Failed to reset the calibration ({} could "
                                                  "not be kept for a restore)",
                                                  previous->id));
    }
    return removeStore(path);
}

std::string CalibrationState::historyDirectory() const {
    return directoryOf(path_);
}

void CalibrationState::adopt(const CalibrationRecord& record) {
    stored_ = record;
    loadError_.clear();
    reevaluate();
}

void CalibrationState::adoptIdentity() {
    stored_.reset();
    loadError_.clear();
    reevaluate();
}

CalibrationStatus CalibrationState::status(double localGravity) const {
    CalibrationStatus status;
    status.error = error_;
    status.gravity = localGravity;
    if (!active_)
        return status;
    status.calibrated = true;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            status.matrix[size_t(i * 3 + j)] = model_.S(i, j);
        // The offset applied now (with hardware offsets, the residual).
        status.offset[size_t(i)] = model_.O(i);
    }
    status.calibratedAtUs = active_->createdAtUs > 0 ? uint64_t(active_->createdAtUs) : 0;
    status.gravity = active_->gravity;
    status.id = active_->id;
    if (active_->temperatureC)
        status.temperatureC = *active_->temperatureC;
    if (active_->gyro && active_->gyro->axes) {
        const GyroAxes& axes = *active_->gyro->axes;
        status.gyroScale.assign(axes.scale.begin(), axes.scale.end());
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                status.gyroMisalignment.push_back(axes.misalignment(i, j));
    }
    return status;
}

} // namespace accel
