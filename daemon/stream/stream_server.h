// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include <sys/types.h>

#include "api.h"
#include "base/result.h"
#include "base/units.h"
#include "sensor/reading.h"
#include "stream/fd_budget.h"
#include "stream/protocol.h"

typedef struct sd_event sd_event;

/*
 * The readings socket (docs/socket-protocol.md): corrected accelerometer
 * readings fanned out to any number of local clients from the caller's
 * sd-event loop.  One thread, non-blocking sockets, each sample encoded once
 * per wire format, and a bounded queue per client so that no client can delay
 * the sensor, another client, or grow the daemon's memory.
 */
namespace accel {

struct StreamOptions {
    // Socket to create when listenFd < 0.  A stale socket at the path is
    // replaced and the parent directory is created.
    std::string path = api::kDefaultSocketPath;
    // An already listening socket (systemd socket activation, sd_listen_fds):
    // used as is; the server takes ownership.  -1: create `path`.
    int listenFd = -1;
    mode_t mode = 0660;
    // Group that owns a socket we create, when that group exists.
    std::string group = "accelcal";
    unsigned maxClients = 64;
    // Descriptors never given to clients (stream/fd_budget.h): a client
    // that would leave fewer free is refused like one over maxClients.
    size_t fdReserve = stream::kFdReserve;
    // Bytes of unsent output one client may have queued; further readings
    // for that client are dropped (and counted) until it catches up.
    size_t queueLimitBytes = 256 * 1024;
    // A client that accepts no byte at all for this long while output waits
    // is disconnected.
    uint64_t stallTimeoutUs = 5'000'000;
    // Longest command line a client may send (bytes, newline excluded).
    size_t maxLineBytes = 4096;
    // The latency of a client that asks for none, and the most granted
    // (StreamInfo::defaultLatencyMs).
    double defaultLatencyMs = kDefaultLatencyMs;
};

struct StreamStats {
    uint64_t accepted = 0;  // connections accepted
    uint64_t refused = 0;   // connections refused at the limit
    uint64_t cutOff = 0;    // clients disconnected by the server (stall, overlong line)
    uint64_t dropped = 0;   // readings dropped for slow clients, all clients together
    uint64_t published = 0; // readings published
};

class StreamServer {
public:
    // Attaches to `event` (which must outlive the server); listens at once.
    static Result<std::unique_ptr<StreamServer>> create(sd_event* event,
                                                        const StreamOptions& options);
    ~StreamServer();
    StreamServer(const StreamServer&) = delete;
    StreamServer& operator=(const StreamServer&) = delete;

    // Updates what new clients' HELLO says; when the calibration state or id
    // changes, connected clients get a CALIBRATION line.
    void setInfo(const StreamInfo& info);
    // The same for one part of it, keeping the rest: callers that learn the
    // calibration and the device state in different places cannot make each
    // other's part flap.
    void setCalibration(bool calibrated, const std::string& calibrationId);
    void setDevice(const std::string& device, double rateHz, bool temperature = false,
                   bool gyro = false);
    void setState(const std::string& state);
    void setDefaultLatency(double ms);
    const StreamInfo& info() const;

    // Fans readings out to every watching client; never blocks.  Each
    // client's readings are sent once waiting for the next publish() (one
    // more batch of the same size) would make them older than its latency:
    // a client with the default latency costs one send() per default
    // latency, whatever the others asked for.
    void publish(std::span<const Reading> readings);

    // What the clients need of the sensor: the shortest latency a watching
    // client was granted (the default's when none watches), which the
    // sensor's refill must not exceed.  A duration, handed as it is to
    // SampleSource::setRefillLatency: the ms of the wire stay in here.
    std::chrono::nanoseconds refillLatency() const;
    // Called when clientCount() or refillLatency() changed, from the
    // loop, never from inside publish()'s fan-out.
    void setDemandListener(std::function<void()> listener);

    size_t clientCount() const;
    StreamStats stats() const;
    // The path clients connect to (from options, or getsockname() of listenFd).
    const std::string& path() const;

    class Private;

private:
    explicit StreamServer(std::unique_ptr<Private> d);
    std::unique_ptr<Private> d_;
};

} // namespace accel
