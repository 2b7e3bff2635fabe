// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * stream-bench: the readings socket under load.  Starts stream-harness (a
 * StreamServer publishing synthetic readings at --rate in batches of
 * --batch), connects --clients real clients from this process (one epoll
 * thread), and reports for the server process alone:
 *   CPU   % of one core, from /proc/PID/schedstat (ns on CPU) over the run
 *   RSS   VmRSS and VmHWM from /proc/PID/status at the end
 *   latency  publish() (the reading's t_ns, CLOCK_MONOTONIC) to the moment a
 *            client has the complete line, p50/p99/max over all clients
 * and checks that every client got every reading in order.
 *
 *   stream-bench --harness PATH [--rate 1000] [--clients 64] [--batch 1] [--seconds 10]
 *   stream-bench --connect SOCKET --pid PID [--clients 64] [--seconds 10]   (accelcald)
 *       [--fast N --fast-latency MS]
 *   iio_readdev ... | stream-bench --records 16:8 --pid PID [--seconds 10]
 *
 * With --connect, t_ns is the sample's time on the driver's clock
 * (CLOCK_REALTIME, HELLO's "clock"), so latency is end to end: from the
 * sample to the moment the client holds its line.  --fast N makes the last
 * N clients ask for --fast-latency ms ({"cmd":"watch","latency_ms":MS}); their
 * latency is reported apart from the others'.  They connect after the
 * others (the server must serve them first whatever the order it accepted
 * them in) and are read by a thread of their own, as a control loop would
 * be its own process: the default clients' batches, parsed here, do not
 * stand between them and their readings.  --temp and --gyro make every
 * client watch with "temp":true and "gyro":true.  The server's wake-ups per second are its
 * voluntary and involuntary context switches, all threads.  --records SIZE:OFFSET reads raw IIO
 * scan records of SIZE bytes from stdin (iio_readdev's output), the little-endian s64 timestamp at
 * OFFSET, and reports the same figures for the reader --pid (a bare libiio reader), per sample.
 */
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <fmt/core.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace {

int64_t clockNs(clockid_t clock) {
    timespec now{};
    clock_gettime(clock, &now);
    return int64_t(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

int64_t monotonicNs() {
    return clockNs(CLOCK_MONOTONIC);
}

uint64_t cpuNs(pid_t pid) {
    std::ifstream file(fmt::format("/proc/{}/schedstat", pid));
    uint64_t onCpu = 0;
    file >> onCpu;
    return onCpu;
}

// Context switches of every thread of PID: how often it woke up (or was
// preempted), whatever woke it.
uint64_t contextSwitches(pid_t pid) {
    uint64_t total = 0;
    std::error_code error;
    for (const auto& task :
         std::filesystem::directory_iterator(fmt::format("/proc/{}/task", pid), error)) {
        std::ifstream status(task.path() / "status");
        std::string word;
        while (status >> word) {
            if (word == "voluntary_ctxt_switches:" || word == "nonvoluntary_ctxt_switches:") {
                uint64_t n = 0;
                status >> n;
                total += n;
            }
            status.ignore(4096, '\n');
        }
    }
    return total;
}

size_t statusKiB(pid_t pid, const std::string& key) {
    std::ifstream status(fmt::format("/proc/{}/status", pid));
    std::string word;
    size_t value = 0;
    while (status >> word) {
        if (word == key) {
            status >> value;
            return value;
        }
        status.ignore(4096, '\n');
    }
    return 0;
}

struct Harness {
    pid_t pid = -1;
    int toChild = -1;
    FILE* fromChild = nullptr;

    bool start(const std::string& exe, const std::vector<std::string>& args) {
        int in[2], out[2];
        if (pipe2(in, O_CLOEXEC) < 0 || pipe2(out, O_CLOEXEC) < 0)
            return false;
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
        posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
        std::vector<char*> argv{const_cast<char*>(exe.c_str())};
        for (const auto& arg : args)
            argv.push_back(const_cast<char*>(arg.c_str()));
        argv.push_back(nullptr);
        const int r = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        close(in[0]);
        close(out[1]);
        toChild = in[1];
        fromChild = fdopen(out[0], "r");
        return r == 0;
    }

    std::string command(const std::string& line) {
        const std::string text = line + "\n";
        if (write(toChild, text.data(), text.size()) != ssize_t(text.size()))
            return {};
        return readLine();
    }

    std::string readLine() {
        char buffer[512];
        if (!fgets(buffer, sizeof(buffer), fromChild))
            return {};
        std::string reply(buffer);
        while (!reply.empty() && reply.back() == '\n')
            reply.pop_back();
        return reply;
    }

    void stop() {
        if (pid < 0)
            return;
        close(toChild);
        waitpid(pid, nullptr, 0);
        fclose(fromChild);
    }
};

struct Client {
    int fd = -1;
    std::string buffer;
    uint64_t nextSeq = 0; // 0: waiting for HELLO
    uint64_t received = 0;
    bool broken = false;
    bool fast = false;    // asked for --fast-latency
    bool watched = false; // fast: its WATCH reply came (readings before it are not counted)
    std::string granted;  // fast: the WATCH reply's latency_ms
};

// Handles complete lines; keeps the tail.
void consume(Client& client, int64_t nowNs, bool measuring, std::vector<int64_t>& latencies) {
    size_t start = 0;
    for (size_t nl; (nl = client.buffer.find('\n', start)) != std::string::npos; start = nl + 1) {
        const std::string_view line(client.buffer.data() + start, nl - start);
        if (client.nextSeq == 0) {
            client.nextSeq = line.starts_with(R"({"class":"HELLO")") ? 1 : 0;
            client.broken = client.nextSeq == 0;
            continue;
        }
        if (line.starts_with(R"({"class":"WATCH")")) {
            client.watched = true;
            const size_t at = line.find(R"("latency_ms":)");
            if (at != std::string_view::npos)
                client.granted =
                    std::string(line.substr(at + 13, line.find_first_of(",}", at) - at - 13));
            continue;
        }
        if (line.starts_with(R"({"class":"DEVICE")"))
            continue; // the idle daemon woke up: state streaming
        constexpr std::string_view seqKey = R"({"class":"ACCEL","seq":)";
        if (!line.starts_with(seqKey)) {
            client.broken = true; // DROPPED or anything else: not lossless
            continue;
        }
        const uint64_t seq = std::strtoull(line.data() + seqKey.size(), nullptr, 10);
        if (client.received == 0)
            client.nextSeq = seq; // joined mid-stream
        client.broken = client.broken || seq != client.nextSeq;
        client.nextSeq = seq + 1;
        ++client.received;
        const size_t t = line.find(R"("t_ns":)");
        if (measuring && t != std::string_view::npos && (!client.fast || client.watched))
            latencies.push_back(nowNs - std::strtoll(line.data() + t + 7, nullptr, 10));
    }
    client.buffer.erase(0, start);
}

double percentileUs(const std::vector<int64_t>& sorted, double p) {
    return sorted.empty() ? 0.0 : double(sorted[size_t(p * double(sorted.size() - 1))]) / 1e3;
}

// iio_readdev's output on stdin: latency of each record and the reader's CPU.
int readRecords(const std::string& layout, pid_t reader, double seconds, double warmup) {
    size_t size = 0, offset = 0;
    if (std::sscanf(layout.c_str(), "%zu:%zu", &size, &offset) != 2 || size == 0 ||
        offset + 8 > size)
        return 2;
    std::vector<int64_t> latencies;
    std::vector<char> chunk(1 << 16);
    std::string pending;
    const int64_t begin = monotonicNs();
    const int64_t measureFrom = begin + int64_t(warmup * 1e9);
    const int64_t end = measureFrom + int64_t(seconds * 1e9);
    uint64_t cpuStart = 0, switchesStart = 0, samples = 0;
    bool measuring = false;
    for (int64_t now = begin; now < end; now = monotonicNs()) {
        if (!measuring && now >= measureFrom) {
            measuring = true;
            cpuStart = cpuNs(reader);
            switchesStart = contextSwitches(reader);
            samples = 0;
        }
        const ssize_t got = read(STDIN_FILENO, chunk.data(), chunk.size());
        const int64_t receivedAt = clockNs(CLOCK_REALTIME);
        if (got <= 0)
            break;
        pending.append(chunk.data(), size_t(got));
        size_t at = 0;
        for (; at + size <= pending.size(); at += size) {
            int64_t t = 0;
            std::memcpy(&t, pending.data() + at + offset, sizeof(t)); // little-endian host
            if (measuring) {
                latencies.push_back(receivedAt - t);
                ++samples;
            }
        }
        pending.erase(0, at);
    }
    const uint64_t cpu = cpuNs(reader) - cpuStart;
    const uint64_t switches = contextSwitches(reader) - switchesStart;
    std::sort(latencies.begin(), latencies.end());
    fmt::print("reader (pid {}), {} s: CPU {:.3f} % of one core, {:.0f} ns per sample, {:.1f} "
               "wake-ups/s, {} samples, "
               "latency (sample to reader) p50 {:.0f} us p99 {:.0f} us max {:.0f} us\n",
               reader, seconds, double(cpu) / (seconds * 1e9) * 100,
               samples ? double(cpu) / double(samples) : 0.0, double(switches) / seconds, samples,
               percentileUs(latencies, 0.5), percentileUs(latencies, 0.99),
               percentileUs(latencies, 1.0));
    return samples > 0 ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Readings-socket benchmark"};
    std::string harnessPath;
    double rate = 1000;
    unsigned clientCount = 64, batch = 1;
    double seconds = 10, warmup = 1;
    std::string connectPath;
    pid_t serverPid = -1;
    auto* harnessOption = app.add_option("--harness", harnessPath, "stream-harness executable");
    app.add_option("--connect", connectPath,
                   "measure a running server (accelcald) on this socket instead")
        ->excludes(harnessOption);
    app.add_option("--pid", serverPid, "with --connect: the server's pid");
    app.add_option("--rate", rate);
    app.add_option("--clients", clientCount);
    app.add_option("--batch", batch);
    app.add_option("--seconds", seconds);
    app.add_option("--warmup", warmup);
    bool realtime = false;
    app.add_flag("--realtime", realtime,
                 "run harness and clients SCHED_FIFO, above a busy machine's other work");
    unsigned fastCount = 0;
    double fastLatencyMs = 2;
    app.add_option("--fast", fastCount, "with --connect: clients that ask for --fast-latency");
    app.add_option("--fast-latency", fastLatencyMs, "ms");
    bool temp = false;
    app.add_flag("--temp", temp, "every client watches with \"temp\":true");
    bool gyro = false;
    app.add_flag("--gyro", gyro, "every client watches with \"gyro\":true");
    std::string records;
    app.add_option("--records", records,
                   "SIZE:OFFSET: read IIO scan records from stdin, timestamp at OFFSET")
        ->excludes(harnessOption);
    CLI11_PARSE(app, argc, argv);

    signal(SIGPIPE, SIG_IGN);
    fastCount = std::min(fastCount, clientCount);
    if (realtime) {
        // The harness inherits the policy through posix_spawn.
        const sched_param param{.sched_priority = 10};
        if (sched_setscheduler(0, SCHED_FIFO, &param) < 0) {
            fmt::print(stderr, "Failed to set SCHED_FIFO: {}\n", std::strerror(errno));
            return 1;
        }
    }
    if (!records.empty())
        return readRecords(records, serverPid, seconds, warmup);
    char dir[] = "/tmp/accelcal-bench-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    // With --connect the readings' t_ns is the driver's clock, not ours:
    // latency is only measured against the harness.
    const bool external = !connectPath.empty();
    const std::string path = external ? connectPath : std::string(dir) + "/readings.sock";
    Harness harness;
    if (external) {
        harness.pid = serverPid;
    } else if (harnessPath.empty() ||
               !harness.start(harnessPath,
                              {"--socket", path, "--rate", fmt::format("{}", rate), "--batch",
                               fmt::format("{}", batch), "--log-level", "warning"}) ||
               !harness.readLine().starts_with("ready")) {
        fmt::print(stderr, "Failed to start the harness {}\n", harnessPath);
        return 1;
    }

    // Fast clients in an epoll set and a thread of their own (see above).
    const int epoll = epoll_create1(EPOLL_CLOEXEC);
    const int fastEpoll = epoll_create1(EPOLL_CLOEXEC);
    std::vector<Client> clients(clientCount);
    for (size_t i = 0; i < clients.size(); ++i) {
        Client& client = clients[i];
        client.fast = i + fastCount >= clients.size();
        client.fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
        if (connect(client.fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) < 0) {
            fmt::print(stderr, "Failed to connect: {}\n", std::strerror(errno));
            return 1;
        }
        epoll_event event{EPOLLIN, {.ptr = &client}};
        epoll_ctl(client.fast ? fastEpoll : epoll, EPOLL_CTL_ADD, client.fd, &event);
        const std::string members =
            fmt::format("{}{}", temp ? ",\"temp\":true" : "", gyro ? ",\"gyro\":true" : "");
        std::string watch;
        if (client.fast)
            watch =
                fmt::format("{{\"cmd\":\"watch\",\"latency_ms\":{}{}}}\n", fastLatencyMs, members);
        else if (!members.empty())
            watch = fmt::format("{{\"cmd\":\"watch\"{}}}\n", members);
        if (!watch.empty() &&
            send(client.fd, watch.data(), watch.size(), MSG_NOSIGNAL) != ssize_t(watch.size()))
            return 1;
    }
    if (!external)
        harness.command("start");

    std::vector<int64_t> latencies, fastLatencies;
    latencies.reserve(size_t(rate * seconds * clientCount) + 1024);
    fastLatencies.reserve(size_t(rate * seconds * fastCount) + 1024);
    // accelcald's t_ns is the sample's time on the driver's clock
    // (CLOCK_REALTIME), the harness's the publish() time on CLOCK_MONOTONIC.
    const clockid_t clock = external ? CLOCK_REALTIME : CLOCK_MONOTONIC;
    const int64_t begin = monotonicNs();
    const int64_t measureFrom = begin + int64_t(warmup * 1e9);
    const int64_t end = measureFrom + int64_t(seconds * 1e9);
    auto serve = [&](int set, size_t count, std::vector<int64_t>& into,
                     const std::function<void()>& onMeasure) {
        std::vector<char> chunk(1 << 16);
        std::vector<epoll_event> events(std::max<size_t>(1, count));
        bool measuring = false;
        for (int64_t now = monotonicNs(); now < end; now = monotonicNs()) {
            if (!measuring && now >= measureFrom) {
                measuring = true;
                if (onMeasure)
                    onMeasure();
            }
            const int n = epoll_wait(set, events.data(), int(events.size()), 100);
            for (int i = 0; i < n; ++i) {
                auto& client = *static_cast<Client*>(events[i].data.ptr);
                const ssize_t got = recv(client.fd, chunk.data(), chunk.size(), 0);
                // Taken per client, after its recv(): the moment it holds the data.
                const int64_t receivedAt = clockNs(clock);
                if (got <= 0) {
                    client.broken = true;
                    epoll_ctl(set, EPOLL_CTL_DEL, client.fd, nullptr);
                    continue;
                }
                client.buffer.append(chunk.data(), size_t(got));
                consume(client, receivedAt, measuring, into);
            }
        }
    };
    std::thread fastThread;
    if (fastCount > 0)
        fastThread = std::thread([&] { serve(fastEpoll, fastCount, fastLatencies, {}); });
    uint64_t cpuStart = 0, switchesStart = 0;
    size_t rssStart = 0;
    serve(epoll, clientCount - fastCount, latencies, [&] {
        cpuStart = cpuNs(harness.pid);
        switchesStart = contextSwitches(harness.pid);
        rssStart = statusKiB(harness.pid, "VmRSS:");
    });
    if (fastThread.joinable())
        fastThread.join();
    const uint64_t cpuEnd = cpuNs(harness.pid);
    const uint64_t switchesEnd = contextSwitches(harness.pid);
    const size_t rss = statusKiB(harness.pid, "VmRSS:");
    const size_t hwm = statusKiB(harness.pid, "VmHWM:");
    // Anonymous memory is the process's own; file pages are shared libraries.
    const size_t anon = statusKiB(harness.pid, "RssAnon:");
    if (!external) {
        harness.command("stop");
        harness.stop();
    }

    std::sort(latencies.begin(), latencies.end());
    std::sort(fastLatencies.begin(), fastLatencies.end());
    auto percentile = [&](double p) { return percentileUs(latencies, p); };
    size_t lossless = 0;
    uint64_t received = 0;
    for (const Client& client : clients) {
        lossless += !client.broken && client.received > 0;
        received += client.received;
        close(client.fd);
    }
    const double cpuPercent = double(cpuEnd - cpuStart) / (seconds * 1e9) * 100;
    std::string latency = fmt::format("latency{} p50 {:.0f} us p99 {:.0f} us max {:.0f} us",
                                      external ? " (sample to client)" : "", percentile(0.5),
                                      percentile(0.99), percentile(1.0));
    if (fastCount > 0)
        latency +=
            fmt::format(" ({} default clients), {} clients at {} ms (granted {}): p50 {:.0f} "
                        "us p99 {:.0f} us max {:.0f} us",
                        clientCount - fastCount, fastCount, fastLatencyMs, clients.back().granted,
                        percentileUs(fastLatencies, 0.5), percentileUs(fastLatencies, 0.99),
                        percentileUs(fastLatencies, 1.0));
    fmt::print(
        "{}: {} clients, {} s: server CPU {:.2f} % of one core ({:.0f} ns per sample), {:.1f} "
        "wake-ups/s, RSS {} KiB "
        "(anon {}, start {}, peak {}), {}, {} readings received, {}/{} clients lossless and in "
        "order\n",
        external ? fmt::format("{} (pid {})", path, serverPid)
                 : fmt::format("harness at {} Hz in batches of {}{}", rate, batch,
                               realtime ? ", SCHED_FIFO" : ""),
        clientCount, seconds, cpuPercent, double(cpuEnd - cpuStart) / (rate * seconds),
        double(switchesEnd - switchesStart) / seconds, rss, anon, rssStart, hwm, latency, received,
        lossless, clientCount);
    std::filesystem::remove_all(dir);
    return lossless == clientCount ? 0 : 1;
}
