// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "base/unique_fd.h"
#include "sensor/sample_source.h"

/*
 * A sample source the test scripts: real readiness (an eventfd that the
 * daemon's loop watches like the libiio source's epoll fd), samples and
 * failures pushed by the test.  The Script is what the opener sees: whether
 * a device is there, how often it was opened, and the source now open.
 */
namespace accel::testing {

class ScriptedSource;

struct Script {
    bool present = true;
    Error absent{-ENODEV, "No inv_mpu6050-family device at local: (found: none)"};
    unsigned opens = 0;
    ScriptedSource* current = nullptr;
    SourceInfo info;
    // The chip's offset registers, when the test gives it some: they keep
    // their value across opens (like the chip across a driver's buffer
    // off/on) and add (register - factory) x 8 counts to every pushed
    // sample (+-2 g).  powerCycle() puts the factory values back.
    std::optional<std::array<int32_t, 3>> registers;
    std::array<int32_t, 3> factory{};
    unsigned registerWrites = 0;
    void powerCycle() { registers = factory; }
    std::vector<std::chrono::nanoseconds> refillLatencies; // every setRefillLatency(), in order

    Script();
    Result<std::unique_ptr<SampleSource>> open(const SourceConfig& config);
};

class ScriptedSource final : public SampleSource {
public:
    explicit ScriptedSource(Script& script);
    ~ScriptedSource() override;

    Result<void> start(double rateHz) override;
    void stop() override;
    int fd() const override { return ready_.get(); }
    Result<size_t> read(std::span<Sample> out) override;
    Result<void> setRefillLatency(std::chrono::nanoseconds latency) override {
        script_.refillLatencies.push_back(latency);
        return {};
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }
    Result<std::array<int32_t, 3>> readOffsetRegisters() override;
    // EBUSY while started, as the driver answers while its buffer runs.
    Result<void> writeOffsetRegisters(const std::array<int32_t, 3>& registers) override;

    // Queues samples and makes fd() readable.
    void push(const std::vector<Sample>& samples);
    // The next read() fails with this error (the device went away, ...).
    void failWith(const Error& error);
    // Changes what info() says (a source that learns its real rate).
    SourceInfo& mutableInfo() { return info_; }
    bool started() const { return ready_.valid(); }

private:
    void signal();
    Script& script_;
    SourceInfo info_;
    SourceStats stats_;
    UniqueFd ready_;
    std::deque<Sample> queue_;
    std::optional<Error> failure_;
};

} // namespace accel::testing
