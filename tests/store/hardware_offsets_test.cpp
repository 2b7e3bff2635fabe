// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Hardware offsets (store/hardware_offsets.h): the register arithmetic, and
 * the [hardware-offsets] section of the calibration store.
 */
#include <cerrno>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "base/units.h"
#include "store/calibration_store.h"
#include "store/hardware_offsets.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;

constexpr double k2g = 0.000598; // in_accel_scale at +-2 g
constexpr double k16g = 0.004785;

TEST(HardwareOffsets, RegisterUnitInCountsFollowsTheFullScaleRange) {
    // One unit is 1/2048 g: 8 counts at +-2 g (16384/g), 1 at +-16 g.
    EXPECT_EQ(offsetRegisterCounts(k2g), 8);
    EXPECT_EQ(offsetRegisterCounts(0.001196), 4);
    EXPECT_EQ(offsetRegisterCounts(0.002392), 2);
    EXPECT_EQ(offsetRegisterCounts(k16g), 1);
    for (double other : {0.0, -0.000598, 0.0007, 0.01, std::nan("")})
        EXPECT_FALSE(offsetRegisterCounts(other)) << other;
}

TEST(HardwareOffsets, SplitMovesTheOffsetInStepsOfTwoUnitsKeepingBit0) {
    // 100.4, -37 and 0 counts at +-2 g: -12.55, 4.625 and 0 units, so -12,
    // +4 and 0 in even steps.
    const Vec3 O(100.4 * k2g, -37 * k2g, 0);
    const OffsetRegisters factory{-2915, 1601, 1234};
    Result<OffsetSplit> split = splitOffset(O, k2g, factory);
    ASSERT_TRUE(split) << split.error().message;
    EXPECT_EQ(split->written, (OffsetRegisters{-2915 - 12, 1601 + 4, 1234}));
    for (size_t i = 0; i < 3; ++i)
        EXPECT_EQ(split->written[i] & 1, factory[i] & 1) << "bit 0 is the chip's";
    // What is left is below one step (2 units = 16 counts) on every axis.
    EXPECT_NEAR(split->residual[0], (100.4 - 96) * k2g, 1e-12);
    EXPECT_NEAR(split->residual[1], (-37 + 32) * k2g, 1e-12);
    EXPECT_EQ(split->residual[2], 0);
    for (int i = 0; i < 3; ++i)
        EXPECT_LE(std::abs(split->residual[i]), 8 * k2g + 1e-12);
    // The two together are the fitted offset again.
    EXPECT_TRUE(offsetAtRegisters(split->residual, k2g, split->written, factory).isApprox(O));
}

TEST(HardwareOffsets, SplitStaysWithinTheRegister) {
    // An offset beyond what int16 holds: the register is clamped, with bit 0
    // kept, and the rest stays in the residual.
    const Vec3 O(-2 * kStandardGravity, 2 * kStandardGravity, 0);
    const OffsetRegisters factory{32000, -32001, 0};
    Result<OffsetSplit> split = splitOffset(O, k16g, factory);
    ASSERT_TRUE(split);
    EXPECT_EQ(split->written[0], 32766);
    EXPECT_EQ(split->written[1], -32767);
    EXPECT_TRUE(offsetAtRegisters(split->residual, k16g, split->written, factory).isApprox(O));

    EXPECT_FALSE(splitOffset(O, 0.0007, factory));
    EXPECT_FALSE(splitOffset(Vec3(std::nan(""), 0, 0), k2g, factory));
}

TEST(HardwareOffsets, OffsetAtOtherRegistersAddsWhatTheChipAdds) {
    // Registers 10 units higher add 80 counts at +-2 g to every reading: the
    // offset seen is 80 counts larger.
    const Vec3 O(0.01, 0.02, 0.03);
    Vec3 moved = offsetAtRegisters(O, k2g, {0, 0, 0}, {10, -10, 0});
    EXPECT_NEAR(moved[0], 0.01 + 80 * k2g, 1e-12);
    EXPECT_NEAR(moved[1], 0.02 - 80 * k2g, 1e-12);
    EXPECT_EQ(moved[2], 0.03);
}

TEST(HardwareOffsets, RegistersParseAsThreeInt16) {
    EXPECT_EQ(parseOffsetRegisters("1 -2 3"), (OffsetRegisters{1, -2, 3}));
    EXPECT_EQ(parseOffsetRegisters(" -32768\t32767 0 "), (OffsetRegisters{-32768, 32767, 0}));
    for (const char* bad : {"", "1 2", "1 2 3 4", "1 2 32768", "1 2 x", "1.5 2 3", "1 2 3\x01"})
        EXPECT_FALSE(parseOffsetRegisters(bad)) << bad;
    EXPECT_EQ(formatOffsetRegisters({-1, 0, 32767}), "-1 0 32767");
}

CalibrationRecord withHardwareOffsets() {
    CalibrationRecord r = sampleRecord();
    r.model.O << 0.0012, -0.0034, 0.0005;
    r.hardwareOffsets = HardwareOffsets{{-2915, 1601, 1234}, {-2927, 1605, 1230}};
    return r;
}

TEST(HardwareOffsets, StoreRoundTripsTheSection) {
    const CalibrationRecord r = withHardwareOffsets();
    const std::string text = formatCalibration(r);
    EXPECT_NE(text.find("\n[hardware-offsets]\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nfactory = -2915 1601 1234\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nwritten = -2927 1605 1230\n"), std::string::npos) << text;
    Result<CalibrationRecord> back = parseCalibration(text);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_TRUE(sameRecord(*back, r));
}

TEST(HardwareOffsets, AFileWithoutTheSectionReadsAsBefore) {
    // Every store written before hardware offsets existed.
    Result<CalibrationRecord> back = parseCalibration(formatCalibration(sampleRecord()));
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_FALSE(back->hardwareOffsets);
    EXPECT_EQ(formatCalibration(sampleRecord()).find("hardware"), std::string::npos);
}

TEST(HardwareOffsets, ABadSectionIsRefusedWithItsLine) {
    const std::string good = formatCalibration(withHardwareOffsets());
    auto replaced = [&](const std::string& from, const std::string& to) {
        std::string text = good;
        size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return text.replace(at, from.size(), to);
    };
    const struct {
        std::string text;
        std::string message;
    } cases[] = {
        {replaced("written = -2927 1605 1230\n", ""), "[hardware-offsets] written is missing"},
        {replaced("factory = -2915 1601 1234\n", ""), "[hardware-offsets] factory is missing"},
        {replaced("written = -2927 1605 1230", "written = -2927 1605"), "expected 3 register"},
        {replaced("written = -2927", "written = 40000"), "'40000' is not a register value"},
        {replaced("written = -2927", "written = -2926"), "changes bit 0"},
        {replaced("written = ", "writen = "), "unknown key 'writen' in [hardware-offsets]"},
        {good + "written = 1 2 3\n", "given twice"},
    };
    for (const auto& c : cases) {
        Result<CalibrationRecord> r = parseCalibration(c.text);
        ASSERT_FALSE(r) << c.text;
        EXPECT_NE(r.error().message.find(c.message), std::string::npos)
            << r.error().message << "\nexpected: " << c.message;
    }
    // A record that would not read back is never written.
    CalibrationRecord bad = withHardwareOffsets();
    bad.hardwareOffsets->written[0] += 1;
    EXPECT_FALSE(validateCalibration(bad));
    bad.hardwareOffsets->written[0] = 1 << 20;
    EXPECT_FALSE(validateCalibration(bad));
}

} // namespace
} // namespace accel
