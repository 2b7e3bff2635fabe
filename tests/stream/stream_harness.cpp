// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * stream-harness: a StreamServer on an sd-event loop fed with synthetic
 * readings, for process-level tests and the benchmark.  It takes the socket
 * from systemd socket activation (LISTEN_FDS) when given one, as accelcald
 * does, or creates --socket.  Control lines on stdin, one reply line each:
 *   publish N     publish N readings now            -> ok
 *   start / stop  publish --batch readings every --batch/--rate seconds
 *   calibrate ID  announce a new calibration id     -> ok
 *   stats         -> {"clients":..,"published":..,"dropped":..,...}
 * Reading k has seq k, t_ns = CLOCK_MONOTONIC at publish (for latency),
 * x = k % 1000 / 1000, y = -k % 7, z = 9.80665, raw = corrected + 0.5,
 * counts = (k % 32768, -1, 16400); with --gyro, the device has a gyro and
 * reading k's angular rate is (k % 1000 / 1000, -0.25, 0.125) rad/s, its
 * uncorrected one 0.02 rad/s more on each axis, its gyro counts
 * (k % 1000, -235, 117).
 */
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <systemd/sd-daemon.h>
#include <systemd/sd-event.h>
#include <unistd.h>

#include "base/log.h"
#include "stream/stream_server.h"

namespace {

using namespace accel;

struct Harness {
    sd_event* event = nullptr;
    std::unique_ptr<StreamServer> server;
    StreamInfo info;
    double rateHz = 1000;
    unsigned batch = 1;
    uint64_t limit = 0; // stop after this many readings when started (0: never)
    uint64_t nextSeq = 1;
    uint64_t periodUs = 1000;
    uint64_t dueUs = 0;
    sd_event_source* timer = nullptr;
    std::string input;
    std::vector<Reading> readings;

    void publish(size_t count) {
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        const int64_t ns = int64_t(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
        readings.resize(count);
        for (Reading& r : readings) {
            const uint64_t k = nextSeq++;
            r.seq = k;
            r.timestampNs = ns;
            r.corrected = {double(k % 1000) / 1000, -double(k % 7), 9.80665};
            r.raw = {r.corrected[0] + 0.5, r.corrected[1] + 0.5, r.corrected[2] + 0.5};
            r.counts = {int16_t(k % 32768), -1, 16400};
            if (info.gyro) {
                r.gyro = std::array<double, 3>{double(k % 1000) / 1000, -0.25, 0.125};
                r.gyroRaw = {(*r.gyro)[0] + 0.02, (*r.gyro)[1] + 0.02, (*r.gyro)[2] + 0.02};
                r.gyroCounts = {int16_t(k % 1000), -235, 117};
            }
        }
        server->publish(readings);
    }

    void reply(const std::string& line) {
        fmt::print("{}\n", line);
        std::fflush(stdout);
    }

    void command(const std::string& line) {
        if (line.rfind("publish ", 0) == 0) {
            publish(std::stoul(line.substr(8)));
            reply("ok");
        } else if (line == "start") {
            sd_event_now(event, CLOCK_MONOTONIC, &dueUs);
            sd_event_source_set_time(timer, dueUs + periodUs);
            sd_event_source_set_enabled(timer, SD_EVENT_ON);
            reply("ok");
        } else if (line == "stop") {
            sd_event_source_set_enabled(timer, SD_EVENT_OFF);
            reply("ok");
        } else if (line.rfind("calibrate ", 0) == 0) {
            info.calibrated = true;
            info.calibrationId = line.substr(10);
            server->setInfo(info);
            reply("ok");
        } else if (line == "stats") {
            const StreamStats s = server->stats();
            reply(fmt::format(R"({{"clients":{},"published":{},"dropped":{},"cut_off":{},)"
                              R"("refused":{},"accepted":{}}})",
                              server->clientCount(), s.published, s.dropped, s.cutOff, s.refused,
                              s.accepted));
        } else if (line == "quit") {
            sd_event_exit(event, 0);
        } else {
            reply("error unknown command");
        }
    }

    static int onTimer(sd_event_source* source, uint64_t, void* userdata) noexcept {
        auto* self = static_cast<Harness*>(userdata);
        try {
            self->publish(self->batch);
        } catch (const std::exception& e) {
            log::error("Failed to publish: {}", e.what());
        }
        // An absolute schedule: no drift, whatever the loop's latency.
        self->dueUs += self->periodUs;
        sd_event_source_set_time(source, self->dueUs + self->periodUs);
        if (self->limit && self->nextSeq > self->limit)
            sd_event_source_set_enabled(source, SD_EVENT_OFF);
        return 0;
    }

    static int onInput(sd_event_source*, int fd, uint32_t, void* userdata) noexcept {
        auto* self = static_cast<Harness*>(userdata);
        char buffer[4096];
        const ssize_t n = read(fd, buffer, sizeof(buffer));
        if (n <= 0) {
            sd_event_exit(self->event, 0);
            return 0;
        }
        try {
            self->input.append(buffer, size_t(n));
            for (size_t nl; (nl = self->input.find('\n')) != std::string::npos;) {
                const std::string line = self->input.substr(0, nl);
                self->input.erase(0, nl + 1);
                self->command(line);
            }
        } catch (const std::exception& e) {
            log::error("Failed to run a harness command: {}", e.what());
        }
        return 0;
    }
};

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"StreamServer test harness with synthetic readings"};
    StreamOptions options;
    Harness harness;
    unsigned stallMs = 5000;
    std::string level = "info";
    harness.info = {"mpu6050", 1000, false, ""};
    app.add_option("--socket", options.path, "socket path (without socket activation)");
    app.add_option("--rate", harness.rateHz, "readings per second when started");
    app.add_option("--batch", harness.batch, "readings per publish() call");
    app.add_option("--count", harness.limit, "stop publishing after this many readings");
    app.add_option("--max-clients", options.maxClients);
    app.add_option("--queue-limit", options.queueLimitBytes);
    app.add_option("--stall-timeout-ms", stallMs);
    app.add_option("--group", options.group);
    app.add_option("--device", harness.info.device);
    app.add_flag("--gyro", harness.info.gyro, "the device has a gyro: readings carry one");
    app.add_option("--log-level", level);
    CLI11_PARSE(app, argc, argv);
    options.stallTimeoutUs = uint64_t(stallMs) * 1000;
    if (auto parsed = log::parseLevel(level))
        log::setMaxLevel(*parsed);
    harness.info.rateHz = harness.rateHz;
    harness.periodUs = uint64_t(1e6 * harness.batch / harness.rateHz);

    // As accelcald does: an inherited socket wins over the path.
    const int fds = sd_listen_fds(1);
    if (fds > 1) {
        log::error("Expected at most one socket from systemd, got {}", fds);
        return 1;
    }
    if (fds == 1)
        options.listenFd = SD_LISTEN_FDS_START;

    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    sigprocmask(SIG_BLOCK, &signals, nullptr);
    sd_event_default(&harness.event);
    sd_event_add_signal(harness.event, nullptr, SIGTERM, nullptr, nullptr);
    sd_event_add_signal(harness.event, nullptr, SIGINT, nullptr, nullptr);

    auto server = StreamServer::create(harness.event, options);
    if (!server) {
        log::error("{}", server.error().message);
        return 1;
    }
    harness.server = std::move(*server);
    harness.server->setInfo(harness.info);
    sd_event_add_time(harness.event, &harness.timer, CLOCK_MONOTONIC, 0, 1, Harness::onTimer,
                      &harness);
    sd_event_source_set_enabled(harness.timer, SD_EVENT_OFF);
    sd_event_add_io(harness.event, nullptr, STDIN_FILENO, EPOLLIN, Harness::onInput, &harness);
    harness.reply("ready " + harness.server->path());

    const int r = sd_event_loop(harness.event);
    sd_event_source_disable_unref(harness.timer);
    harness.server.reset();
    sd_event_unref(harness.event);
    return r < 0 ? 1 : 0;
}
