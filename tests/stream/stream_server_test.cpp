// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "stream/stream_server.h"
#include "stream_test_util.h"

namespace accel {
namespace {

using testing::EventLoop;
using testing::TestClient;

using testing::TempDir;

using testing::Publisher;
constexpr auto reading = testing::testReading;

struct Fixture {
    TempDir dir;
    EventLoop loop;
    std::unique_ptr<StreamServer> server;

    explicit Fixture(StreamOptions options = {}) {
        options.path = dir / "run/accelcal/readings.sock";
        auto created = StreamServer::create(loop.get(), options);
        EXPECT_TRUE(created) << created.error().message;
        if (created)
            server = std::move(*created);
        server->setInfo({"mpu6050", 1000, true, "cal-1"});
    }

    std::unique_ptr<TestClient> connect() {
        auto client = std::make_unique<TestClient>(server->path());
        EXPECT_TRUE(client->connected());
        return client;
    }

    // Runs the loop until the server has accepted `count` clients.
    void waitForClients(size_t count) {
        EXPECT_TRUE(loop.runUntil([&] { return server->clientCount() == count; }));
    }
};

// Runs the loop until the client holds reading `seq`: the last readings of
// a publisher that stopped are sent within the default latency (batching).
void receiveUpTo(Fixture& f, TestClient& client, uint64_t seq) {
    const std::string wanted = "\"seq\":" + std::to_string(seq) + ",";
    EXPECT_TRUE(f.loop.runUntil([&] {
        client.poll();
        return client.buffer().find(wanted) != std::string::npos;
    }));
}

// Checks the client's lines: HELLO, then ACCEL 1..count in order, no gaps.
void expectEverySampleInOrder(TestClient& client, uint64_t count) {
    client.poll();
    auto hello = client.nextJson();
    ASSERT_TRUE(hello);
    EXPECT_EQ((*hello)["class"], "HELLO");
    for (uint64_t seq = 1; seq <= count; ++seq) {
        auto line = client.nextJson();
        ASSERT_TRUE(line) << "missing seq " << seq;
        ASSERT_EQ((*line)["class"], "ACCEL");
        ASSERT_EQ((*line)["seq"], seq);
    }
    EXPECT_FALSE(client.nextLine());
}

TEST(StreamServer, SixtyFourClientsAtOneKilohertzGetEverySampleInOrder) {
    Fixture f;
    std::vector<std::unique_ptr<TestClient>> clients;
    for (int i = 0; i < 64; ++i)
        clients.push_back(f.connect());
    f.waitForClients(64);

    Publisher publisher(f.loop.get(), *f.server, 1000);
    ASSERT_TRUE(f.loop.runUntil([&] {
        for (auto& client : clients)
            client->poll();
        return publisher.done();
    }));
    for (auto& client : clients) {
        receiveUpTo(f, *client, 1000);
        expectEverySampleInOrder(*client, 1000);
    }
    EXPECT_EQ(f.server->stats().dropped, 0u);
    EXPECT_EQ(f.server->clientCount(), 64u);
}

size_t countOf(const std::string& text, std::string_view what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

TEST(StreamServer, ALowLatencyClientGetsEveryBatchAndTheOthersTheirs) {
    Fixture f; // 1 kHz, default latency 40 ms = 40 samples
    unsigned demands = 0;
    f.server->setDemandListener([&] { ++demands; });
    auto fast = f.connect();
    auto slow = f.connect();
    f.waitForClients(2);
    EXPECT_EQ(f.server->refillLatency(), std::chrono::milliseconds(40));
    fast->send("{\"cmd\":\"watch\",\"latency_ms\":2}\n");
    ASSERT_TRUE(f.loop.runUntil([&] {
        fast->poll();
        return fast->buffer().find("WATCH") != std::string::npos;
    }));
    EXPECT_NE(fast->buffer().find("\"latency_ms\":2"), std::string::npos) << fast->buffer();
    EXPECT_EQ(f.server->refillLatency(), std::chrono::milliseconds(2));
    EXPECT_GE(demands, 2u); // the clients came, then one asked for 2 ms
    slow->poll();
    slow->buffer().clear();
    fast->buffer().clear();

    // Batches of 2 (the refill the sensor now makes), published without
    // running the loop: what a client holds was sent by publish() itself.
    uint64_t seq = 1;
    for (int batch = 1; batch <= 20; ++batch) {
        const std::vector<Reading> readings{reading(seq), reading(seq + 1)};
        seq += 2;
        f.server->publish(readings);
        fast->poll();
        slow->poll();
        EXPECT_EQ(countOf(fast->buffer(), "ACCEL"), size_t(2 * batch)) << batch;
        // The slow client's 40 go out once the next batch would make the
        // oldest older than 40 ms: with the 20th.
        EXPECT_EQ(countOf(slow->buffer(), "ACCEL"), batch < 20 ? 0u : 40u) << batch;
    }

    // The low-latency client leaves: the default is the demand again.
    fast.reset();
    ASSERT_TRUE(f.loop.runUntil([&] { return f.server->clientCount() == 1; }));
    EXPECT_EQ(f.server->refillLatency(), std::chrono::milliseconds(40));
}

TEST(StreamServer, HeldReadingsGoOutWhenTheSensorStops) {
    Fixture f;
    auto client = f.connect();
    f.waitForClients(1);
    const Reading r = reading(1);
    f.server->publish(std::span(&r, 1));
    client->poll();
    EXPECT_EQ(countOf(client->buffer(), "ACCEL"), 0u); // held: 39 more fit in 40 ms
    // No further publish(): the batching timer sends it within the latency.
    receiveUpTo(f, *client, 1);
}

TEST(StreamServer, AClientThatNeverReadsIsCutOffWithoutDelayingOthers) {
    Fixture f({.queueLimitBytes = 8192, .stallTimeoutUs = 200'000});
    auto reader = f.connect();
    auto silent = f.connect();
    int small = 4096;
    setsockopt(silent->fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
    f.waitForClients(2);

    // Bursts of 50 readings per millisecond fill the silent client's
    // socket and queue quickly.
    uint64_t next = 1;
    bool cutOff = false;
    sd_event_source* timer = nullptr;
    struct Context {
        StreamServer* server;
        uint64_t* next;
    } context{f.server.get(), &next};
    sd_event_add_time_relative(
        f.loop.get(), &timer, CLOCK_MONOTONIC, 1000, 1,
        [](sd_event_source* source, uint64_t, void* userdata) {
            auto* c = static_cast<Context*>(userdata);
            std::vector<Reading> batch;
            for (int i = 0; i < 50; ++i)
                batch.push_back(reading((*c->next)++));
            c->server->publish(batch);
            sd_event_source_set_time_relative(source, 1000);
            sd_event_source_set_enabled(source, SD_EVENT_ONESHOT);
            return 0;
        },
        &context);
    ASSERT_TRUE(f.loop.runUntil([&] {
        reader->poll();
        cutOff = f.server->clientCount() == 1;
        return cutOff && next > 2000;
    }));
    sd_event_source_disable_unref(timer);
    const uint64_t published = next - 1;

    EXPECT_EQ(f.server->stats().cutOff, 1u);
    EXPECT_GT(f.server->stats().dropped, 0u);
    expectEverySampleInOrder(*reader, published);

    // The silent client finds what fitted, a DROPPED report maybe, then EOF.
    while (silent->poll()) {
    }
    auto hello = silent->nextJson();
    ASSERT_TRUE(hello);
    EXPECT_EQ((*hello)["class"], "HELLO");
    EXPECT_TRUE(silent->closed());
}

TEST(StreamServer, RefusesClientsOverTheLimitWithAReason) {
    Fixture f({.maxClients = 2});
    auto a = f.connect();
    auto b = f.connect();
    f.waitForClients(2);
    auto c = f.connect();
    ASSERT_TRUE(f.loop.runUntil([&] { return !c->poll(); }));
    auto refusal = c->nextJson();
    ASSERT_TRUE(refusal);
    EXPECT_EQ((*refusal)["class"], "ERROR");
    EXPECT_EQ((*refusal)["code"], "too-many-clients");
    EXPECT_EQ(f.server->clientCount(), 2u);
    EXPECT_EQ(f.server->stats().refused, 1u);
}

// Idle clients under a descriptor limit lower than max-clients needs: the
// server refuses them before the reserve is touched, so the process can
// still open what notify, the store and a reload need.  In a child process
// (a death test's fork): it lowers the hard limit, which cannot be undone.
// The child reports by _exit(): no exit handlers or static destructors run
// in the fork (under the sanitizers, gtest's would be checked twice).
[[noreturn]] void runClientsUnderALowDescriptorLimit() {
    const size_t limit = testing::openFdCount() + 120;
    const rlimit low{limit, limit};
    if (setrlimit(RLIMIT_NOFILE, &low) != 0)
        _exit(10);
    Fixture f({.maxClients = 1000, .fdReserve = 32});
    std::vector<std::unique_ptr<TestClient>> clients;
    bool refused = false;
    // Both ends live in this process: two descriptors per client.
    while (!refused && clients.size() < 200) {
        auto client = std::make_unique<TestClient>(f.server->path());
        if (!client->connected())
            _exit(11); // the test's own socket() failed first
        if (!f.loop.runUntil([&] {
                client->poll();
                return client->buffer().find('\n') != std::string::npos || client->closed();
            }))
            _exit(12);
        auto line = client->nextJson();
        refused = line && (*line)["class"] == "ERROR" && (*line)["code"] == "too-many-clients";
        clients.push_back(std::move(client));
    }
    if (!refused)
        _exit(13);
    // The reserve is there: 30 more descriptors open.
    std::vector<UniqueFd> spare;
    for (int i = 0; i < 30; ++i) {
        spare.emplace_back(open("/dev/null", O_RDONLY | O_CLOEXEC));
        if (!spare.back())
            _exit(14);
    }
    // And the server still serves the clients it took.
    _exit(f.server->clientCount() + 1 == clients.size() ? 0 : 15);
}

TEST(StreamServerDeathTest, IdleClientsNeverTakeTheDescriptorReserve) {
    EXPECT_EXIT(runClientsUnderALowDescriptorLimit(), ::testing::ExitedWithCode(0), "");
}

TEST(StreamServer, RaisesTheSoftDescriptorLimitToWhatMaxClientsNeeds) {
    rlimit before{};
    ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &before), 0);
    const rlim_t needed = 2000 + 64 + 32;
    if (before.rlim_max != RLIM_INFINITY && before.rlim_max < needed)
        GTEST_FAIL() << "the hard limit " << before.rlim_max << " is below " << needed;
    rlimit soft = before;
    soft.rlim_cur = 1024;
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &soft), 0);
    {
        Fixture f({.maxClients = 2000});
        rlimit after{};
        ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &after), 0);
        EXPECT_EQ(after.rlim_cur, needed);
    }
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &before), 0);
}

TEST(StreamServer, GarbageAndAMegabyteLineGetErrorsAndEveryoneCarriesOn) {
    Fixture f;
    auto healthy = f.connect();
    auto noisy = f.connect();
    f.waitForClients(2);

    std::string abuse = "garbage\n{\"cmd\":\"watch\",\"rate_hz\":\n{\"cmd\":";
    abuse += std::string(1 << 20, 'x');
    abuse += "\n{\"cmd\":\"ping\",\"id\":\"after\"}\n";
    std::string_view left = abuse;
    uint64_t seq = 1;
    ASSERT_TRUE(f.loop.runUntil([&] {
        left.remove_prefix(noisy->sendSome(left));
        const Reading r = reading(seq++);
        f.server->publish(std::span(&r, 1));
        healthy->poll();
        noisy->poll();
        return left.empty() && noisy->buffer().find("PONG") != std::string::npos;
    }));
    std::vector<std::string> errors;
    bool pong = false;
    while (auto line = noisy->nextJson()) {
        if ((*line)["class"] == "ERROR")
            errors.push_back((*line)["code"]);
        pong = pong || (*line)["class"] == "PONG";
    }
    EXPECT_EQ(errors, (std::vector<std::string>{"bad-json", "bad-json", "line-too-long"}));
    EXPECT_TRUE(pong);
    EXPECT_EQ(f.server->clientCount(), 2u);
    receiveUpTo(f, *healthy, seq - 1);
    expectEverySampleInOrder(*healthy, seq - 1);
}

TEST(StreamServer, AnnouncesCalibrationChanges) {
    Fixture f;
    auto client = f.connect();
    f.waitForClients(1);
    f.server->setInfo({"mpu6050", 1000, true, "cal-2"});
    ASSERT_TRUE(f.loop.runUntil([&] {
        client->poll();
        return client->buffer().find("CALIBRATION") != std::string::npos;
    }));
    EXPECT_EQ((*client->nextJson())["class"], "HELLO");
    auto change = client->nextJson();
    EXPECT_EQ((*change)["class"], "CALIBRATION");
    EXPECT_EQ((*change)["calibration_id"], "cal-2");
}

TEST(StreamServer, PartialSettersChangeOnlyTheirPart) {
    Fixture f;
    auto client = f.connect();
    f.waitForClients(1);
    f.server->setState("streaming");
    f.server->setCalibration(false, "");
    f.server->setState("streaming"); // unchanged: no line
    f.server->setDevice("mpu6500", 500);
    ASSERT_TRUE(f.loop.runUntil([&] {
        client->poll();
        return client->buffer().find("mpu6500") != std::string::npos;
    }));
    std::vector<std::string> classes;
    while (auto line = client->nextJson())
        classes.push_back((*line)["class"]);
    EXPECT_EQ(classes, (std::vector<std::string>{"HELLO", "DEVICE", "CALIBRATION", "DEVICE"}));
    const StreamInfo info = f.server->info();
    EXPECT_EQ(info.device, "mpu6500");
    EXPECT_EQ(info.rateHz, 500);
    EXPECT_FALSE(info.calibrated);
    EXPECT_EQ(info.state, "streaming");
}

TEST(StreamServer, AHalfClosedClientStillReceives) {
    Fixture f;
    auto client = f.connect();
    shutdown(client->fd(), SHUT_WR);
    f.waitForClients(1);
    f.loop.runUntil([] { return false; }, std::chrono::milliseconds(50));
    const Reading r = reading(1);
    f.server->publish(std::span(&r, 1));
    ASSERT_TRUE(f.loop.runUntil([&] {
        client->poll();
        return client->buffer().find("ACCEL") != std::string::npos;
    }));
    EXPECT_EQ(f.server->clientCount(), 1u);
}

TEST(StreamServer, SocketIsMode0660InItsGroupWithItsDirectoryCreated) {
    TempDir dir;
    EventLoop loop;
    const std::string path = dir / "a/b/readings.sock";
    // The test box has no accelcal group; "daemon" (gid 1) stands in.
    auto server = StreamServer::create(loop.get(), {.path = path, .group = "daemon"});
    ASSERT_TRUE(server) << server.error().message;
    struct stat st {};
    ASSERT_EQ(stat(path.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    EXPECT_EQ(st.st_mode & 07777, 0660u);
    EXPECT_EQ(st.st_gid, getgrnam("daemon")->gr_gid);
    server->reset();
    EXPECT_FALSE(std::filesystem::exists(path)) << "the server removes the socket it made";

    auto other = StreamServer::create(loop.get(), {.path = path, .group = "no-such-group-x"});
    ASSERT_TRUE(other) << "a missing group is not an error";
    ASSERT_EQ(stat(path.c_str(), &st), 0);
    EXPECT_EQ(st.st_gid, getegid());
}

TEST(StreamServer, ReplacesAStaleSocketButNotALiveOneOrAFile) {
    TempDir dir;
    EventLoop loop;
    const std::string path = dir / "readings.sock";
    {
        // A socket left bound but not accepting: what a crash leaves behind.
        UniqueFd stale(socket(AF_UNIX, SOCK_STREAM, 0));
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
        ASSERT_EQ(bind(stale.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    }
    auto first = StreamServer::create(loop.get(), {.path = path});
    ASSERT_TRUE(first) << first.error().message;

    auto second = StreamServer::create(loop.get(), {.path = path});
    ASSERT_FALSE(second);
    EXPECT_EQ(second.error().code, -EADDRINUSE);

    const std::string file = dir / "plain-file";
    { std::ofstream(file) << "not a socket"; }
    auto third = StreamServer::create(loop.get(), {.path = file});
    ASSERT_FALSE(third);
    EXPECT_TRUE(std::filesystem::is_regular_file(file));
}

TEST(StreamServer, ServesAnInheritedListeningSocket) {
    TempDir dir;
    EventLoop loop;
    const std::string path = dir / "activated.sock";
    // What systemd hands over with socket activation.
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    ASSERT_EQ(listen(fd, 8), 0);

    auto server = StreamServer::create(loop.get(), {.path = "/nonexistent/x.sock", .listenFd = fd});
    ASSERT_TRUE(server) << server.error().message;
    EXPECT_EQ((*server)->path(), path);
    TestClient client(path);
    ASSERT_TRUE(loop.runUntil([&] {
        client.poll();
        return client.buffer().find('\n') != std::string::npos;
    }));
    EXPECT_EQ((*client.nextJson())["class"], "HELLO");
    server->reset();
    EXPECT_TRUE(std::filesystem::exists(path)) << "systemd owns an inherited socket's path";
}

TEST(StreamServer, RefusesAnInheritedFdThatIsNotAListeningSocket) {
    EventLoop loop;
    int pipes[2];
    ASSERT_EQ(pipe(pipes), 0);
    close(pipes[1]);
    auto server = StreamServer::create(loop.get(), {.listenFd = pipes[0]});
    ASSERT_FALSE(server);
    EXPECT_EQ(server.error().code, -ENOTSOCK);
}

TEST(StreamServer, AThousandConnectDisconnectCyclesLeakNothing) {
    Fixture f;
    auto cycle = [&](int times) {
        for (int i = 0; i < times; ++i) {
            auto client = f.connect();
            if (i % 2)
                client->send("{\"cmd\":\"watch\",\"raw\":true}\n");
            f.waitForClients(1);
            const Reading r = reading(uint64_t(i));
            f.server->publish(std::span(&r, 1));
            client.reset();
            f.waitForClients(0);
        }
    };
    cycle(100); // allocator and sd-event reach their steady state
    const size_t fds = testing::openFdCount();
    [[maybe_unused]] const size_t rss = testing::residentKiB();
    cycle(1000);
    EXPECT_EQ(testing::openFdCount(), fds);
#if !ACCELCAL_ASAN
    // Under AddressSanitizer freed memory is quarantined, so RSS grows by
    // design; LeakSanitizer checks for leaks there instead.
    EXPECT_LE(testing::residentKiB(), rss + 256) << "RSS grew from " << rss << " KiB";
#endif
    EXPECT_EQ(f.server->stats().accepted, 1100u);
}

} // namespace
} // namespace accel
