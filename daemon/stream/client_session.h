// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "stream/encoded_batch.h"
#include "stream/line_reader.h"
#include "stream/output_queue.h"
#include "stream/protocol.h"

namespace accel::stream {

struct SessionLimits {
    size_t queueLimitBytes = 256 * 1024;
    size_t maxLineBytes = 4096;
};

/*
 * One client's side of the protocol, without the socket: what it asked for
 * (format, raw, decimation), its command parser, its bounded output queue
 * and drop accounting.  The server moves bytes in and out; everything a
 * client can make the daemon do is decided here.
 */
class ClientSession {
public:
    // Queues the HELLO line.
    ClientSession(const SessionLimits& limits, const StreamInfo& info);

    // Bytes read from the client; replies are queued.
    void receive(std::string_view bytes, const StreamInfo& info);
    // Queues this client's share of a batch, dropping what does not fit.
    void offer(EncodedBatch& batch);
    // Announces a change of calibration (CALIBRATION) or device, rate or
    // state (DEVICE).
    void infoChanged(const StreamInfo& before, const StreamInfo& now);

    std::string_view pending() const { return output_.pending(); }
    size_t pendingBytes() const { return output_.size(); }
    void consume(size_t bytes) { output_.consume(bytes); }

    // The client let replies pile up beyond every limit (it sends commands
    // but never reads): the server must disconnect it.
    bool overflowed() const { return overflowed_; }
    uint64_t droppedTotal() const { return droppedTotal_; }
    const ClientView& view() const { return view_; }
    // Samples its latency allows to wait before they are sent (0: the rate
    // is not known yet, send at once).
    size_t latencySamples() const { return latencySamples_; }
    // It takes readings now (watching, not cut off).
    bool watching() const { return view_.enabled && !overflowed_; }

    // Room for control messages beyond the readings' queue limit, so that
    // HELLO, ERROR and DROPPED still get through to a client that lags.
    static constexpr size_t kControlReserve = 64 * 1024;

private:
    void handleLine(std::string_view line, const StreamInfo& info);
    void queueControl(std::string_view json);
    void queueControl(std::string_view json, WireFormat format);
    void queueDropped();
    void take(EncodedBatch& batch, Encoding encoding, size_t index);
    void grantLatency(const StreamInfo& info);

    SessionLimits limits_;
    LineReader lines_;
    OutputQueue output_;
    ClientView view_;
    double requestedHz_ = 0;
    double requestedLatencyMs_ = 0; // 0: the default
    size_t latencySamples_ = 0;
    unsigned skip_ = 0; // readings still to skip before the next one is sent
    uint64_t pendingDrops_ = 0;
    uint64_t droppedTotal_ = 0;
    bool overflowed_ = false;
};

} // namespace accel::stream
