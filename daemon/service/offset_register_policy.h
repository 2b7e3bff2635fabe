// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <optional>

#include "sensor/sample_source.h"
#include "service/calibration_state.h"
#include "store/daemon_config.h"
#include "store/hardware_offsets.h"

namespace accel {

/*
 * The chip's offset registers (in_accel_{x,y,z}_calibbias,
 * store/hardware_offsets.h): what they should hold (the record's values
 * with hardware-offsets on, the factory values otherwise), putting that
 * there on every open, and where a fitted O goes for the store.  Its own
 * class because the daemon only needs three answers of it: is a restart
 * needed, are they off their factory values, and what to store.
 */
class OffsetRegisterPolicy {
public:
    // Both outlive the policy; `config` is the daemon's, reloads included.
    OffsetRegisterPolicy(CalibrationState& calibration, const DaemonConfig& config);

    // On a source that is open but not started: reads the registers, learns
    // the factory values, writes what they should hold and reads them back.
    void apply(SampleSource& source);

    // The registers hold something other than they should now (the setting,
    // the store or a Reset changed it): a reopen of the source fixes that.
    bool stale() const { return registers_ && wanted() != registers_; }
    // Known and not at their factory values.
    bool offFactory() const { return registers_ && factory_ && *registers_ != *factory_; }
    // Read back as the factory values (unknown ones are not).
    bool atFactory() const { return registers_ && registers_ == factory_; }
    const std::optional<OffsetRegisters>& factory() const { return factory_; }

    // Runs `reopen` (which reopens the source) with the factory values as
    // the ones wanted, whatever the store says: Reset's first step.
    void restoreFactory(const std::function<void()>& reopen);

    // `fitted`'s O, made with the registers as they are now, for the store:
    // moved into the registers with hardware-offsets on, or made relative
    // to the factory values otherwise.
    CalibrationRecord place(const CalibrationRecord& fitted) const;

private:
    std::optional<OffsetRegisters> wanted() const;

    CalibrationState& calibration_;
    const DaemonConfig& config_;
    // As last read (nullopt: unknown), and the factory values once known
    // (from the store, or as first found).
    std::optional<OffsetRegisters> registers_;
    std::optional<OffsetRegisters> factory_;
    bool restoringFactory_ = false;
};

} // namespace accel
