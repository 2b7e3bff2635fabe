// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "base/result.h"
#include "fit/model.h"

/*
 * Hardware offsets: part of the fitted offset O moved into the chip's own
 * accelerometer offset registers (XA_OFFS_H/L, YA_OFFS_H/L, ZA_OFFS_H/L at
 * 0x06-0x0B on the MPU6050, 0x77/0x7A/0x7D on the MPU6500 family), which the
 * inv_mpu6050 driver exposes as in_accel_{x,y,z}_calibbias: the driver
 * writes the integer given there to the register pair as a big-endian
 * int16, and reads it back the same way (inv_mpu6050_sensor_set/_show), so
 * the attribute is the register value itself, not a physical unit.
 *
 * What the register means (InvenSense's register map and its offset
 * application note; the Motion Driver's mpu_set_accel_bias_6050_reg):
 *  - it holds the factory trim at power-up (loaded from OTP; the driver's
 *    probe resets the chip, so it is back after every rebind or power
 *    cycle), and the chip adds the register's value to its output, so a
 *    change is relative to that factory value, which must be kept;
 *  - its unit is 1/2048 g in the 16 bits (the +-16 g format at every
 *    full-scale setting): at +-2 g one unit is 8 output counts;
 *  - bit 0 is reserved (temperature compensation) and must stay as the
 *    factory left it, so the offset moves in steps of two units: 15 bits of
 *    0.98 mg.
 *
 * The section of the calibration store that records it, appended after
 * [calibration]:
 *
 *   [hardware-offsets]
 *   factory = 1234 -567 890     the registers as found, before any write
 *   written = 1250 -583 874     what accelcald wrote; O is the residual at these
 *
 * The record's O is the offset that remains with `written` in the
 * registers.  Whatever the registers actually hold, offsetAtRegisters()
 * gives the O that is right for them, so readings stay correct while a
 * write is pending, failed, or undone by a power cycle.
 */
namespace accel {

// in_accel_{x,y,z}_calibbias, as the driver prints them.
using OffsetRegisters = std::array<int32_t, 3>;

struct HardwareOffsets {
    OffsetRegisters factory{};
    OffsetRegisters written{};
    bool operator==(const HardwareOffsets&) const = default;
};

inline constexpr const char* kHardwareOffsetsSection = "hardware-offsets";

/*
 * Output counts per register unit at `scale` (in_accel_scale, m/s^2 per
 * count): 8, 4, 2, 1 at +-2, 4, 8, 16 g.  Nothing for a scale that is not
 * one of the four (the register's relation to it would be a guess).
 */
std::optional<int> offsetRegisterCounts(double scale);

/*
 * The offset `O` (m/s^2) of a calibration made while the registers held
 * `at`, as it is while they hold `now`: the chip has added
 * (now - at) x counts-per-unit x scale to every reading in between.
 */
Vec3 offsetAtRegisters(const Vec3& O, double scale, const OffsetRegisters& at,
                       const OffsetRegisters& now);

struct OffsetSplit {
    OffsetRegisters written{}; // for the registers
    Vec3 residual;             // for accelcald, at `written`
};

/*
 * Moves as much of `O` (m/s^2, valid at `factory`) into the registers as
 * they can hold: written = factory + an even number of units nearest to
 * -O, kept within int16; the rest is the residual.  Fails for a scale
 * offsetRegisterCounts() does not know.
 */
Result<OffsetSplit> splitOffset(const Vec3& O, double scale, const OffsetRegisters& factory);

// "1 -2 3" and back; parse refuses anything but three int16 values.
std::string formatOffsetRegisters(const OffsetRegisters& registers);
Result<OffsetRegisters> parseOffsetRegisters(std::string_view text);

/*
 * The [hardware-offsets] section of the store, for calibration_store.cpp:
 * one key of it read, the whole checked (bit 0 of `written` must equal the
 * factory's), and written out.
 */
Result<void> assignHardwareOffsetsField(HardwareOffsets& offsets, std::string_view key,
                                        std::string_view value);
Result<void> validateHardwareOffsets(const HardwareOffsets& offsets);
void appendHardwareOffsets(std::string& out, const HardwareOffsets& offsets);

} // namespace accel
