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

/*
 * Real-socket helpers for the in-process server tests: an sd-event loop that
 * runs until a condition holds, and a non-blocking client that collects
 * lines.  Deadlines only stop a broken test from hanging; nothing asserts on
 * time.
 */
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

} // namespace accel::testing
