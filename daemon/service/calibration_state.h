// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>

#include "base/result.h"
#include "bus/calibrator_controller.h"
#include "fit/model.h"
#include "store/calibration_store.h"

namespace accel {

/*
 * The calibration in effect and the store behind it.
 *
 * A missing store means identity (uncalibrated, and says so).  A bad store
 * (unparsable, not finite, S not SPD, or made at another full-scale setting
 * than the device's) is reported and ignored: identity is used, the file is
 * left as it is, and error() says why until a new calibration is saved.
 * commit() writes atomically before anything changes, so a failed write
 * keeps the previous calibration stored and active.
 */
class CalibrationState {
public:
    explicit CalibrationState(std::string path);

    // Reads the store (at start and on SIGHUP).
    void load();
    // The device's scale, once known: decides whether the store applies.
    void setDeviceScale(std::optional<double> scale);
    /*
     * What the chip's offset registers hold and their factory values
     * (nullopt: unknown).  A record is applied with the O that is right for
     * the registers as they are (offsetAtRegisters): a record with hardware
     * offsets was made at its `written` values, one without at the factory
     * values.  So readings stay correct whatever the registers hold, while a
     * write is pending, after one failed, or after a power cycle.  A record
     * with hardware offsets is not applied while the registers are unknown.
     */
    void setDeviceRegisters(std::optional<OffsetRegisters> registers,
                            std::optional<OffsetRegisters> factory);

    /*
     * A change in two steps, so that the write can run off the event loop:
     * check() (on the loop) validates against the device, then the caller
     * runs writeStore()/removeStore() (anywhere: they touch only the file),
     * then adopt()/adoptIdentity() (on the loop) once the file is written.
     */
    Result<void> check(const CalibrationRecord& record) const;
    static Result<void> writeStore(const std::string& path, const CalibrationRecord& record);
    static Result<void> removeStore(const std::string& path);
    /*
     * The same with the history (store/calibration_history.h) beside the
     * store: `previous`, the calibration being replaced or removed, is kept
     * in it first, or nothing changes; `next` joins it after its write (a
     * failure there is only logged: `next` is stored, and is kept once it
     * is replaced).
     */
    static Result<void> replaceStore(const std::string& path, unsigned historyLimit,
                                     const std::optional<CalibrationRecord>& previous,
                                     const CalibrationRecord& next);
    static Result<void> removeStoreKeeping(const std::string& path, unsigned historyLimit,
                                           const std::optional<CalibrationRecord>& previous);
    // Where the history is: the store's directory.
    std::string historyDirectory() const;
    void adopt(const CalibrationRecord& record);
    void adoptIdentity();

    // The model applied to every sample (identity when none applies); with
    // hardware offsets, O is what remains with the registers as they are.
    const CalibrationModel& model() const { return model_; }
    // The store as read (valid in itself), whether or not it applies: what a
    // Reset or a new Save keeps in the history.
    const std::optional<CalibrationRecord>& stored() const { return stored_; }
    const std::optional<CalibrationRecord>& active() const { return active_; }
    const std::string& error() const { return error_; }
    const std::string& path() const { return path_; }

    // For the Sensor interface; `localGravity` shows when uncalibrated.
    CalibrationStatus status(double localGravity) const;

private:
    void reevaluate();

    std::string path_;
    std::optional<CalibrationRecord> stored_; // parsed and valid in itself
    std::string loadError_;                   // why the file was not usable
    std::optional<double> deviceScale_;
    std::optional<OffsetRegisters> deviceRegisters_;
    std::optional<OffsetRegisters> factoryRegisters_;
    std::optional<CalibrationRecord> active_;
    CalibrationModel model_;
    std::string error_;
};

} // namespace accel
