// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream_test_util.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <sys/socket.h>
#include <sys/un.h>

#include "stream/stream_server.h"

namespace accel::testing {

EventLoop::EventLoop() {
    sd_event_new(&event_);
}

EventLoop::~EventLoop() {
    sd_event_unref(event_);
}

bool EventLoop::runUntil(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!done()) {
        if (std::chrono::steady_clock::now() > deadline)
            return false;
        if (sd_event_run(event_, 10'000) < 0)
            return false;
    }
    return true;
}

TestClient::TestClient(const std::string& path) {
    UniqueFd fd(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    if (connect(fd.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0)
        fd_ = std::move(fd);
}

bool TestClient::poll() {
    char chunk[65536];
    while (!closed_) {
        const ssize_t n = recv(fd_.get(), chunk, sizeof(chunk), MSG_DONTWAIT);
        if (n > 0) {
            buffer_.append(chunk, size_t(n));
            continue;
        }
        if (n < 0 && errno == EAGAIN)
            break;
        if (n < 0 && errno == EINTR)
            continue;
        closed_ = true;
    }
    return !closed_;
}

std::optional<std::string> TestClient::nextLine() {
    const size_t nl = buffer_.find('\n');
    if (nl == std::string::npos)
        return std::nullopt;
    std::string line = buffer_.substr(0, nl);
    buffer_.erase(0, nl + 1);
    return line;
}

std::optional<nlohmann::json> TestClient::nextJson() {
    auto line = nextLine();
    if (!line)
        return std::nullopt;
    return nlohmann::json::parse(*line, nullptr, false);
}

size_t TestClient::sendSome(std::string_view text) {
    const ssize_t n = ::send(fd_.get(), text.data(), text.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    return n > 0 ? size_t(n) : 0;
}

void TestClient::send(std::string_view text) {
    while (!text.empty()) {
        const size_t n = sendSome(text);
        if (n == 0)
            return;
        text.remove_prefix(n);
    }
}

size_t openFdCount() {
    size_t count = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
        ++count;
    return count;
}

size_t residentKiB() {
    std::ifstream status("/proc/self/status");
    std::string key;
    size_t value = 0;
    while (status >> key) {
        if (key == "VmRSS:") {
            status >> value;
            return value;
        }
        status.ignore(4096, '\n');
    }
    return 0;
}

TempDir::TempDir() {
    char name[] = "/tmp/accelcal-test-XXXXXX";
    if (char* made = mkdtemp(name))
        path_ = made;
}

TempDir::~TempDir() {
    if (!path_.empty())
        std::filesystem::remove_all(path_);
}

Reading testReading(uint64_t seq) {
    Reading r;
    r.seq = seq;
    r.timestampNs = 1'765'534'512'345'678'901 + int64_t(seq) * 1'000'000;
    r.corrected = {0.001 * double(seq % 1000), -0.02, 9.80665};
    r.raw = {0.5, -0.5, 9.8};
    r.counts = {int16_t(seq % 1000), -836, 16400};
    r.temperatureC = 30 + 0.001 * double(seq % 1000);
    r.gyro = std::array<double, 3>{0.01 + 1e-5 * double(seq % 1000), -0.25, 1.5};
    // The chip's own: 0.02 rad/s more on x (the bias the daemon took off),
    // and registers of its own for each reading.
    r.gyroCounts = {int16_t(28 + seq % 1000 / 100), -235, 1409};
    r.gyroRaw = {0.03 + 1e-5 * double(seq % 1000), -0.25, 1.5};
    return r;
}

Publisher::Publisher(sd_event* event, StreamServer& server, uint64_t count, unsigned perTick)
    : server_(server), count_(count), perTick_(perTick) {
    sd_event_add_time_relative(event, &source_, CLOCK_MONOTONIC, 1000, 1, onTick, this);
}

Publisher::~Publisher() {
    sd_event_source_disable_unref(source_);
}

int Publisher::onTick(sd_event_source* source, uint64_t, void* userdata) {
    auto* self = static_cast<Publisher*>(userdata);
    std::vector<Reading> batch;
    for (unsigned i = 0; i < self->perTick_ && !self->done(); ++i)
        batch.push_back(testReading(self->next_++));
    self->server_.publish(batch);
    if (!self->done()) {
        sd_event_source_set_time_relative(source, 1000);
        sd_event_source_set_enabled(source, SD_EVENT_ONESHOT);
    }
    return 0;
}

} // namespace accel::testing
