// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/offset_register_policy.h"

#include <cerrno>

#include "base/log.h"

namespace accel {

OffsetRegisterPolicy::OffsetRegisterPolicy(CalibrationState& calibration,
                                           const DaemonConfig& config)
    : calibration_(calibration), config_(config) {
}

std::optional<OffsetRegisters> OffsetRegisterPolicy::wanted() const {
    const std::optional<CalibrationRecord>& active = calibration_.active();
    if (active && active->hardwareOffsets && config_.hardwareOffsets && !restoringFactory_)
        return active->hardwareOffsets->written;
    // The factory values otherwise (turned off, Reset, a record made
    // without): nothing to change while they are not known.
    return factory_;
}

void OffsetRegisterPolicy::apply(SampleSource& source) {
    const std::optional<CalibrationRecord>& stored = calibration_.stored();
    const bool needed = config_.hardwareOffsets || (stored && stored->hardwareOffsets);
    auto unknown = [&](const Error& error) {
        if (needed || error.code != -ENOTSUP)
            log::warning("Failed to read the offset registers: {}", error.message);
        registers_.reset();
        calibration_.setDeviceRegisters(std::nullopt, factory_);
    };
    Result<OffsetRegisters> found = source.readOffsetRegisters();
    if (!found)
        return unknown(found.error());
    // The factory values: as the store recorded them before its write, or,
    // before any store did, as the chip holds them when this process first
    // sees it (nothing has written them: the registers hold what the chip
    // loaded at power-up, and accelcald puts them back before it forgets
    // a record that changed them).
    if (stored && stored->hardwareOffsets)
        factory_ = stored->hardwareOffsets->factory;
    else if (!factory_)
        factory_ = *found;
    calibration_.setDeviceRegisters(*found, factory_);
    calibration_.setDeviceScale(source.info().scale);

    const std::optional<OffsetRegisters> want = wanted();
    if (want && *want != *found) {
        if (Result<void> written = source.writeOffsetRegisters(*want); !written)
            log::warning("Failed to set the offset registers to {}: {}; accelcald corrects for "
                         "what they hold",
                         formatOffsetRegisters(*want), written.error().message);
        else
            log::info("Offset registers (in_accel_{{x,y,z}}_calibbias) set to {} (factory {})",
                      formatOffsetRegisters(*want), formatOffsetRegisters(*factory_));
        found = source.readOffsetRegisters();
        if (!found)
            return unknown(found.error());
    }
    registers_ = *found;
    calibration_.setDeviceRegisters(registers_, factory_);
}

CalibrationRecord OffsetRegisterPolicy::place(const CalibrationRecord& fitted) const {
    CalibrationRecord record = fitted;
    record.hardwareOffsets.reset();
    if (!registers_ || !factory_) {
        if (config_.hardwareOffsets)
            log::warning("hardware-offsets is on but the device's offset registers are unknown: "
                         "the whole offset stays with accelcald");
        return record;
    }
    // The poses were captured with the registers as they are now; the
    // store keeps O as it is at the factory values or at what it writes.
    record.model.O = offsetAtRegisters(fitted.model.O, fitted.scale, *registers_, *factory_);
    if (!config_.hardwareOffsets)
        return record;
    Result<OffsetSplit> split = splitOffset(record.model.O, record.scale, *factory_);
    if (!split) {
        log::warning("Hardware offsets: {}; the whole offset stays with accelcald",
                     split.error().message);
        return record;
    }
    record.model.O = split->residual;
    record.hardwareOffsets = HardwareOffsets{*factory_, split->written};
    return record;
}

void OffsetRegisterPolicy::restoreFactory(const std::function<void()>& reopen) {
    restoringFactory_ = true;
    reopen();
    restoringFactory_ = false;
}

} // namespace accel
