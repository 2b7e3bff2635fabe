// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "base/units.h"
#include "store/calibration_store.h"

namespace accel::test {

// A plausible record with awkward numbers: values whose shortest decimal
// form is long, so that a lossy writer shows.
inline CalibrationRecord sampleRecord(double tweak = 0) {
    CalibrationRecord r;
    r.model.S << 1.0012345678901234 + tweak, 0.00031415926535897, -0.00027182818284590,
        0.00031415926535897, 0.99876543210987654, 0.00012345678901234, -0.00027182818284590,
        0.00012345678901234, 1.0023456789012345;
    r.model.O << 0.051234567890123, -0.12345678901234567, 0.3141592653589793 - tweak;
    r.scale = 0.000598;
    r.gravity = kStandardGravity;
    r.device = "mpu6050";
    r.method = "gauss-newton/9";
    r.createdAtUs = 1797071821123456;
    r.id = "0123456789abcdef0123456789abcdef";
    r.metrics = {{"residual_rms", 0.0012345678901234}, {"conditioning", 3.7}, {"poses", 9}};
    return r;
}

inline bool sameThermal(const std::optional<ThermalDrift>& a,
                        const std::optional<ThermalDrift>& b) {
    if (!a || !b)
        return !a && !b;
    return a->referenceC == b->referenceC && a->minC == b->minC && a->maxC == b->maxC &&
           a->coefficients == b->coefficients && a->degree == b->degree;
}

inline bool sameRecord(const CalibrationRecord& a, const CalibrationRecord& b) {
    // Bitwise: exact round trip is the contract, not "close enough".
    return a.model.S == b.model.S && a.model.O == b.model.O && a.scale == b.scale &&
           a.gravity == b.gravity && a.device == b.device && a.method == b.method &&
           a.createdAtUs == b.createdAtUs && a.id == b.id && a.metrics == b.metrics &&
           a.temperatureC == b.temperatureC && a.hardwareOffsets == b.hardwareOffsets &&
           sameThermal(a.thermal, b.thermal) && a.gyro == b.gyro &&
           sameThermal(a.gyroThermal, b.gyroThermal);
}

// `text` reads back as exactly `record`: the store's contract is a bitwise
// round trip, not "close enough".  The parser's message, or the text, when not.
inline ::testing::AssertionResult readsBackAs(const std::string& text,
                                              const CalibrationRecord& record) {
    auto parsed = parseCalibration(text);
    if (!parsed)
        return ::testing::AssertionFailure() << parsed.error().message;
    if (!sameRecord(*parsed, record))
        return ::testing::AssertionFailure() << "reads back as another record:\n" << text;
    return ::testing::AssertionSuccess();
}

// A fresh directory under $TMPDIR, removed with the object.
class TempDir {
public:
    TempDir() {
        std::string pattern = (std::filesystem::temp_directory_path() / "accelcal-store-XXXXXX");
        path_ = ::mkdtemp(pattern.data()) ? pattern : std::string();
    }
    ~TempDir() {
        std::error_code ignored;
        if (!path_.empty())
            std::filesystem::remove_all(path_, ignored);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }

private:
    std::string path_;
};

} // namespace accel::test
