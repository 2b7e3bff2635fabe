// SPDX-License-Identifier: LGPL-2.1-or-later
#include "scripted_source.h"

#include <cerrno>
#include <cstdint>

#include <sys/eventfd.h>
#include <unistd.h>

namespace accel::testing {

Script::Script() {
    info.device = "mpu6050";
    info.uri = "local:";
    info.scale = 0.000598;
    info.rateHz = 50;
    info.buffered = true;
    info.trigger = "mpu6050-dev0";
    info.bufferSamples = 2;
}

Result<std::unique_ptr<SampleSource>> Script::open(const SourceConfig&) {
    ++opens;
    if (!present)
        return std::unexpected(absent);
    auto source = std::make_unique<ScriptedSource>(*this);
    current = source.get();
    return std::unique_ptr<SampleSource>(std::move(source));
}

ScriptedSource::ScriptedSource(Script& script) : script_(script), info_(script.info) {
}

ScriptedSource::~ScriptedSource() {
    if (script_.current == this)
        script_.current = nullptr;
}

Result<void> ScriptedSource::start(double rateHz) {
    ready_.reset(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!ready_)
        return fail(-errno, "eventfd");
    info_.rateHz = rateHz;
    if (!queue_.empty() || failure_)
        signal();
    return {};
}

void ScriptedSource::stop() {
    ready_.reset();
}

void ScriptedSource::signal() {
    if (!ready_)
        return;
    uint64_t one = 1;
    (void)::write(ready_.get(), &one, sizeof(one));
}

void ScriptedSource::push(const std::vector<Sample>& samples) {
    queue_.insert(queue_.end(), samples.begin(), samples.end());
    signal();
}

void ScriptedSource::failWith(const Error& error) {
    failure_ = error;
    signal();
}

Result<size_t> ScriptedSource::read(std::span<Sample> out) {
    uint64_t count = 0;
    (void)::read(ready_.get(), &count, sizeof(count)); // level back to "not readable"
    if (failure_)
        return std::unexpected(*failure_);
    size_t n = 0;
    while (n < out.size() && !queue_.empty()) {
        Sample sample = queue_.front();
        queue_.pop_front();
        if (script_.registers)
            for (size_t i = 0; i < 3; ++i)
                sample.counts[i] =
                    int16_t(sample.counts[i] + ((*script_.registers)[i] - script_.factory[i]) * 8);
        out[n++] = sample;
    }
    stats_.samples += n;
    if (!queue_.empty())
        signal();
    return n;
}

} // namespace accel::testing

namespace accel::testing {

Result<std::array<int32_t, 3>> ScriptedSource::readOffsetRegisters() {
    if (!script_.registers)
        return fail(-ENOTSUP, "no offset registers");
    return *script_.registers;
}

Result<void> ScriptedSource::writeOffsetRegisters(const std::array<int32_t, 3>& registers) {
    if (!script_.registers)
        return fail(-ENOTSUP, "no offset registers");
    if (started())
        return fail(-EBUSY, "Failed to write in_accel_x_calibbias: Device or resource busy");
    ++script_.registerWrites;
    script_.registers = registers;
    return {};
}

} // namespace accel::testing
