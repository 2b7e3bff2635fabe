// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "base/result.h"
#include "base/unique_fd.h"

namespace accel::test {

/*
 * The emulated MPU6050's control socket (tests/emulator, docs/emulator.md)
 * from C++: one command line, one reply line.
 */
class EmuControl {
public:
    // Connects to $ACCELCAL_EMU_CONTROL.
    static Result<EmuControl> connect();

    // The text after "ok", or the "error ..." reply as an Error.
    Result<std::string> command(const std::string& line);
    // "orient X Y Z" etc. reply "seq=N t_ns=T": the first sample to change.
    Result<int64_t> changeAt(const std::string& line);
    Result<nlohmann::json> status();

    // $ACCELCAL_EMU_TRUTH.
    static Result<nlohmann::json> truth();
    // The noise-free counts the truth predicts for a specific-force direction.
    static std::array<double, 3> expectedCounts(const nlohmann::json& truth,
                                                std::array<double, 3> direction, double scale);

private:
    explicit EmuControl(UniqueFd fd) : fd_(std::move(fd)) {}
    UniqueFd fd_;
    std::string buffered_;
};

} // namespace accel::test
