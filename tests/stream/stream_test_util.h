// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <systemd/sd-event.h>

#include "base/unique_fd.h"
#include "sensor/reading.h"

// Whether AddressSanitizer is in: it replaces malloc and grows memory by
// design, so the tests that count allocations or bound memory step aside.
// g++ says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
#define ACCELCAL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ACCELCAL_ASAN 1
#endif
#endif
#ifndef ACCELCAL_ASAN
#define ACCELCAL_ASAN 0
#endif

/*
 * Real-socket helpers for the in-process server tests: an sd-event loop that
 * runs until a condition holds, and a non-blocking client that collects
 * lines.  Deadlines only stop a broken test from hanging; nothing asserts on
 * time.
 */
namespace accel {
class StreamServer;
}

namespace accel::testing {

class EventLoop {
public:
    EventLoop();
    ~EventLoop();
    sd_event* get() const { return event_; }
    // Runs the loop until `done()`; false if it did not happen within `limit`.
    bool runUntil(const std::function<bool()>& done,
                  std::chrono::milliseconds limit = std::chrono::seconds(20));

private:
    sd_event* event_ = nullptr;
};

class TestClient {
public:
    explicit TestClient(const std::string& path);
    bool connected() const { return fd_.valid(); }
    int fd() const { return fd_.get(); }

    // Reads what the socket has now; false once the server closed it.
    bool poll();
    std::optional<std::string> nextLine();
    std::optional<nlohmann::json> nextJson();
    std::string& buffer() { return buffer_; }
    bool closed() const { return closed_; }

    // Sends as much of `text` as the socket takes now; returns bytes sent.
    size_t sendSome(std::string_view text);
    void send(std::string_view text);

private:
    UniqueFd fd_;
    std::string buffer_;
    bool closed_ = false;
};

// A directory of its own under /tmp for a test's sockets, removed with it.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string operator/(const std::string& leaf) const { return path_ + "/" + leaf; }

private:
    std::string path_;
};

size_t openFdCount();
size_t residentKiB();

// Reading number `seq` of a made-up stream at 1 kHz: x follows seq, the
// rest is constant, so a test can check any line it receives.
Reading testReading(uint64_t seq);

// Publishes readings 1..count, `perTick` every millisecond, from a timer on
// the server's loop as the daemon does from the sensor's buffer.
class Publisher {
public:
    Publisher(sd_event* event, StreamServer& server, uint64_t count, unsigned perTick = 1);
    ~Publisher();
    Publisher(const Publisher&) = delete;
    Publisher& operator=(const Publisher&) = delete;
    bool done() const { return next_ > count_; }

private:
    static int onTick(sd_event_source* source, uint64_t usec, void* userdata);

    StreamServer& server_;
    uint64_t count_;
    unsigned perTick_;
    uint64_t next_ = 1;
    sd_event_source* source_ = nullptr;
};

} // namespace accel::testing
