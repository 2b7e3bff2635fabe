// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/client_session.h"

#include <fmt/core.h>

namespace accel::stream {

namespace {

std::string_view trimLine(std::string_view line) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
        line.remove_suffix(1);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t'))
        line.remove_prefix(1);
    return line;
}

} // namespace

ClientSession::ClientSession(const SessionLimits& limits, const StreamInfo& info)
    : limits_(limits), lines_(limits.maxLineBytes) {
    grantLatency(info);
    queueControl(helloJson(info, view_));
}

void ClientSession::receive(std::string_view bytes, const StreamInfo& info) {
    lines_.feed(
        bytes, [&](std::string_view line) { handleLine(line, info); },
        [&] {
            queueControl(
                errorJson("line-too-long", fmt::format("Command longer than {} bytes, ignored",
                                                       limits_.maxLineBytes)));
        });
}

void ClientSession::handleLine(std::string_view line, const StreamInfo& info) {
    line = trimLine(line);
    if (line.empty())
        return;
    auto command = parseCommand(line);
    if (!command) {
        queueControl(errorJson(command.error().code, command.error().message));
        return;
    }
    if (std::holds_alternative<HelloCommand>(*command)) {
        queueControl(helloJson(info, view_));
    } else if (const auto* ping = std::get_if<PingCommand>(&*command)) {
        queueControl(pongJson(ping->idJson));
    } else if (const auto* watch = std::get_if<WatchCommand>(&*command)) {
        // Drops so far belong to the old settings: report them first.
        queueDropped();
        view_.enabled = watch->enable.value_or(true);
        if (watch->raw)
            view_.raw = *watch->raw;
        if (watch->temp)
            view_.temp = *watch->temp;
        if (watch->gyro)
            view_.gyro = *watch->gyro;
        if (watch->gyroRaw)
            view_.gyroRaw = *watch->gyroRaw;
        if (watch->rateHz)
            requestedHz_ = *watch->rateHz;
        if (watch->latencyMs)
            requestedLatencyMs_ = *watch->latencyMs;
        view_.decimation = decimationFor(info.rateHz, requestedHz_);
        grantLatency(info);
        skip_ = 0;
        // The reply states the new settings but is the last message in the
        // old format: a client switching to binary reads it as a line.
        const WireFormat before = view_.format;
        if (watch->format)
            view_.format = *watch->format;
        queueControl(watchJson(info, view_), before);
    }
}

void ClientSession::grantLatency(const StreamInfo& info) {
    const LatencyGrant grant = latencyFor(info.rateHz, info.defaultLatencyMs, requestedLatencyMs_);
    view_.latencyMs = grant.ms;
    latencySamples_ = grant.samples;
}

void ClientSession::infoChanged(const StreamInfo& before, const StreamInfo& now) {
    // A new rate or default changes the grant in samples (a WATCH or HELLO
    // command states it again).
    grantLatency(now);
    if (before.device != now.device || before.rateHz != now.rateHz || before.state != now.state ||
        before.temperature != now.temperature || before.gyro != now.gyro) {
        view_.decimation = decimationFor(now.rateHz, requestedHz_);
        skip_ = 0;
        queueControl(deviceJson(now));
    }
    if (before.calibrated != now.calibrated || before.calibrationId != now.calibrationId)
        queueControl(calibrationJson(now));
}

void ClientSession::queueControl(std::string_view json) {
    queueControl(json, view_.format);
}

void ClientSession::queueControl(std::string_view json, WireFormat format) {
    if (overflowed_)
        return;
    // Worst case framing: the JSON, plus a newline or a binary header.
    if (output_.size() + json.size() + binary::kHeaderSize >
        limits_.queueLimitBytes + kControlReserve) {
        overflowed_ = true;
        return;
    }
    appendControl(output_.tail(), format, json);
}

void ClientSession::queueDropped() {
    if (pendingDrops_ == 0)
        return;
    queueControl(droppedJson(pendingDrops_));
    pendingDrops_ = 0;
}

void ClientSession::offer(EncodedBatch& batch) {
    if (!view_.enabled || overflowed_ || batch.size() == 0)
        return;
    const Encoding encoding =
        encodingFor(view_.format, view_.raw, view_.temp, view_.gyro, view_.gyroRaw);

    // The common case, every reading and room for all: one copy.
    if (view_.decimation == 1 && pendingDrops_ == 0) {
        const std::string_view all = batch.records(encoding, 0, batch.size());
        if (output_.size() + all.size() <= limits_.queueLimitBytes) {
            output_.tail().append(all);
            return;
        }
    }
    for (size_t i = 0; i < batch.size(); ++i) {
        if (skip_ > 0) {
            --skip_;
            continue;
        }
        skip_ = view_.decimation - 1;
        take(batch, encoding, i);
    }
}

void ClientSession::take(EncodedBatch& batch, Encoding encoding, size_t index) {
    const std::string_view record = batch.records(encoding, index, index + 1);
    if (output_.size() + record.size() > limits_.queueLimitBytes) {
        ++pendingDrops_;
        ++droppedTotal_;
        return;
    }
    queueDropped();
    output_.tail().append(record);
}

} // namespace accel::stream
