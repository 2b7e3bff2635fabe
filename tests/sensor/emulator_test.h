// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

/*
 * The fixture of the libiio source tests: the emulated MPU6050's control
 * socket and truth, the board flat, still and normal at the start, a fresh
 * tree at the end, and a source opened and started.
 */
#include <memory>
#include <optional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "emu_control.h"
#include "sensor/sample_source.h"

namespace accel::test {

class EmulatorTest : public ::testing::Test {
protected:
    void SetUp() override {
        Result<EmuControl> c = EmuControl::connect();
        ASSERT_TRUE(c) << c.error().message;
        emu_.emplace(std::move(*c));
        Result<nlohmann::json> t = EmuControl::truth();
        ASSERT_TRUE(t) << t.error().message;
        truth_ = *t;
        ASSERT_TRUE(emu_->command("orient 0 0 1"));
        ASSERT_TRUE(emu_->command("still"));
        ASSERT_TRUE(emu_->command("normal"));
    }
    void TearDown() override {
        if (emu_) {
            EXPECT_TRUE(emu_->command("restore")); // a fresh tree for the next test
        }
    }

    std::unique_ptr<SampleSource> openStarted(double rateHz, SourceConfig config = {}) {
        Result<std::unique_ptr<SampleSource>> s = openIioSource(config);
        EXPECT_TRUE(s) << s.error().message;
        if (!s)
            return nullptr;
        Result<void> started = (*s)->start(rateHz);
        EXPECT_TRUE(started) << started.error().message;
        return started ? std::move(*s) : nullptr;
    }

    std::optional<EmuControl> emu_;
    nlohmann::json truth_;
};

} // namespace accel::test
