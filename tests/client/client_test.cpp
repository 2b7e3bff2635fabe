// SPDX-License-Identifier: LGPL-2.1-or-later
//
// libaccelcal against the real stream server in this process (real sockets,
// the daemon's own protocol code), and against a hostile peer that writes
// whatever bytes a test wants.
#include <algorithm>
#include <atomic>
#include <clocale>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "accelcal-config.h"
#include "accelcal/client.h"
#include "stream/stream_server.h"
#include "stream_test_util.h"

#if !ACCELCAL_ASAN
// Allocations made by this thread while counting is on: the library must
// make none per reading.  glibc's own entry points do the work.
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
namespace {
thread_local bool counting = false;
thread_local size_t allocations = 0;
} // namespace
extern "C" void* malloc(size_t size) {
    allocations += counting;
    return __libc_malloc(size);
}
extern "C" void* calloc(size_t count, size_t size) {
    allocations += counting;
    return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, size_t size) {
    allocations += counting;
    return __libc_realloc(pointer, size);
}
#endif

namespace accel {
namespace {

using testing::EventLoop;

struct ClientDeleter {
    void operator()(accelcal_client* client) const { accelcal_client_free(client); }
};
using Client = std::unique_ptr<accelcal_client, ClientDeleter>;

Client newClient(const std::string& address) {
    Client client(accelcal_client_new(address.c_str()));
    EXPECT_TRUE(client) << std::strerror(errno);
    return client;
}

accelcal_info infoOf(const Client& client) {
    accelcal_info info{};
    EXPECT_EQ(accelcal_client_get_info(client.get(), &info, sizeof(info)), 0);
    return info;
}

using testing::TempDir;

using testing::Publisher;
constexpr auto reading = testing::testReading;

std::unique_ptr<StreamServer> startServer(EventLoop& loop, const std::string& path,
                                          StreamOptions options = {}) {
    options.path = path;
    auto created = StreamServer::create(loop.get(), options);
    EXPECT_TRUE(created) << created.error().message;
    if (!created)
        return nullptr;
    (*created)->setInfo({"mpu6050", 1000, true, "cal-1", "streaming"});
    return std::move(*created);
}

// One process, one thread: the server's loop runs while the client is read
// without waiting (timeout 0), as an application's own loop would.
struct Fixture {
    TempDir dir;
    EventLoop loop;
    std::string path = dir / "readings.sock";
    std::unique_ptr<StreamServer> server = startServer(loop, path);

    // Reads until `want` readings came (or the loop's deadline passed).
    std::vector<accelcal_reading> readSome(const Client& client, size_t want,
                                           Publisher* publisher = nullptr) {
        std::vector<accelcal_reading> got;
        loop.runUntil([&] {
            accelcal_reading r;
            int n;
            while (got.size() < want && (n = accelcal_client_read(client.get(), &r, 0)) == 1)
                got.push_back(r);
            return got.size() >= want && (!publisher || publisher->done());
        });
        return got;
    }
};

void waitConnected(Fixture& f, const Client& client) {
    ASSERT_TRUE(f.loop.runUntil([&] {
        accelcal_client_connect(client.get(), 0);
        return accelcal_client_is_connected(client.get()) == 1;
    }));
}

// HELLO's "temperature": the device has a die temperature channel, whether
// or not this client asked for temp_c.
TEST(Client, HelloSaysWhetherTheDeviceHasATemperature) {
    Fixture f;
    f.server->setInfo({"mpu6050", 1000, true, "cal-1", "streaming", 40, true});
    Client client = newClient(f.path);
    waitConnected(f, client);
    const accelcal_info info = infoOf(client);
    EXPECT_EQ(info.has_temperature, 1);
    EXPECT_EQ(info.temperature, 0); // not asked for
    // A caller built against the header before it: its smaller struct is
    // filled as far as it goes, and nothing beyond.
    struct accelcal_info older[2];
    std::memset(older, 0x5a, sizeof(older));
    const size_t size = offsetof(accelcal_info, has_temperature);
    ASSERT_EQ(accelcal_client_get_info(client.get(), older, size), 0);
    EXPECT_EQ(older[0].connections, 1u);
    EXPECT_EQ(reinterpret_cast<const unsigned char*>(older)[size], 0x5a);
}

TEST(Client, HelloFieldsAndEveryReadingInOrder) {
    Fixture f;
    Client client = newClient(f.path);
    waitConnected(f, client);

    const accelcal_info info = infoOf(client);
    EXPECT_EQ(info.proto, 1);
    EXPECT_EQ(info.proto_minor, ACCELCAL_WIRE_PROTOCOL_MINOR);
    EXPECT_STREQ(info.clock, "realtime");
    EXPECT_STREQ(info.device, "mpu6050");
    EXPECT_STREQ(info.state, "streaming");
    EXPECT_STREQ(info.version, ACCELCAL_VERSION);
    EXPECT_EQ(info.rate_hz, 1000);
    EXPECT_EQ(info.client_rate_hz, 1000);
    EXPECT_EQ(info.calibrated, 1);
    EXPECT_STREQ(info.calibration_id, "cal-1");
    EXPECT_EQ(info.format, ACCELCAL_FORMAT_JSON);
    EXPECT_EQ(info.latency_ms, 40); // the server's default, granted to a client that asks none
    EXPECT_EQ(info.connections, 1u);
    EXPECT_EQ(info.has_temperature, 0); // this server's device has no channel

    Publisher publisher(f.loop.get(), *f.server, 300);
    const auto got = f.readSome(client, 300, &publisher);
    ASSERT_EQ(got.size(), 300u);
    for (size_t i = 0; i < got.size(); ++i) {
        const Reading want = reading(i + 1);
        ASSERT_EQ(got[i].seq, want.seq);
        EXPECT_EQ(got[i].t_ns, want.timestampNs); // exact beyond 2^53
        EXPECT_NEAR(got[i].x, want.corrected[0], 5e-7);
        EXPECT_DOUBLE_EQ(got[i].y, -0.02);
        EXPECT_DOUBLE_EQ(got[i].z, 9.80665);
        EXPECT_TRUE(std::isnan(got[i].raw_x));
        EXPECT_TRUE(std::isnan(got[i].temp_c));
        EXPECT_EQ(got[i].dropped, 0u);
        EXPECT_EQ(got[i].flags, i == 0 ? uint32_t(ACCELCAL_READING_CONNECTED) : 0u);
    }
}

// The message callback sees the daemon's lines as they came: HELLO first,
// then one ACCEL line per reading the application reads.
TEST(Client, TheMessageCallbackSeesEveryLineAsItCame) {
    Fixture f;
    Client client = newClient(f.path);
    std::vector<std::string> lines;
    ASSERT_EQ(accelcal_client_set_message_callback(
                  client.get(),
                  [](const char* json, size_t length, void* userdata) {
                      static_cast<std::vector<std::string>*>(userdata)->emplace_back(json, length);
                  },
                  &lines),
              0);
    waitConnected(f, client);
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines[0].rfind(R"({"class":"HELLO","proto":1,)", 0), 0u) << lines[0];
    Publisher publisher(f.loop.get(), *f.server, 20);
    const auto got = f.readSome(client, 20, &publisher);
    ASSERT_EQ(got.size(), 20u);
    std::vector<std::string> accel;
    for (const std::string& line : lines)
        if (line.rfind(R"({"class":"ACCEL",)", 0) == 0)
            accel.push_back(line);
    ASSERT_GE(accel.size(), 20u);
    EXPECT_EQ(accel[0].find('\n'), std::string::npos);
    // The lines queued before the first reading are read out with it: the
    // 20th reading's line is among the last ones seen.
    const std::string seq = "\"seq\":" + std::to_string(got[19].seq) + ",";
    EXPECT_NE(std::find_if(accel.begin(), accel.end(),
                           [&](const std::string& l) { return l.find(seq) != std::string::npos; }),
              accel.end());
    EXPECT_EQ(accelcal_client_set_message_callback(nullptr, nullptr, nullptr), -EINVAL);
}

TEST(Client, RateRawAndBinaryAreNegotiated) {
    for (auto format : {ACCELCAL_FORMAT_JSON, ACCELCAL_FORMAT_BINARY}) {
        Fixture f;
        Client client = newClient(f.path);
        // Set before connecting: sent in the first watch command.
        ASSERT_EQ(accelcal_client_set_rate(client.get(), 100), 0);
        ASSERT_EQ(accelcal_client_set_raw(client.get(), 1), 0);
        ASSERT_EQ(accelcal_client_set_format(client.get(), format), 0);
        ASSERT_EQ(accelcal_client_set_temperature(client.get(), 1), 0);
        waitConnected(f, client);
        ASSERT_TRUE(f.loop.runUntil([&] {
            accelcal_reading r;
            accelcal_client_read(client.get(), &r, 0); // nothing published yet
            return infoOf(client).decimation == 10;
        }));

        Publisher publisher(f.loop.get(), *f.server, 400);
        const auto got = f.readSome(client, 40, &publisher);
        const accelcal_info info = infoOf(client);
        EXPECT_EQ(info.format, format);
        EXPECT_EQ(info.raw, 1);
        EXPECT_EQ(info.temperature, 1);
        EXPECT_EQ(info.client_rate_hz, 100);
        ASSERT_EQ(got.size(), 40u);
        for (size_t i = 0; i < got.size(); ++i) {
            const Reading want = reading(got[i].seq);
            if (i > 0) {
                EXPECT_EQ(got[i].seq, got[i - 1].seq + 10);
            }
            EXPECT_TRUE(got[i].flags & ACCELCAL_READING_RAW);
            // Binary records carry float32: agree to its precision.
            EXPECT_NEAR(got[i].x, want.corrected[0], 1e-6);
            EXPECT_NEAR(got[i].z, 9.80665, 1e-6);
            EXPECT_NEAR(got[i].raw_x, 0.5, 1e-6);
            EXPECT_NEAR(got[i].raw_z, 9.8, 1e-6);
            EXPECT_EQ(got[i].counts[0], want.counts[0]);
            EXPECT_EQ(got[i].counts[1], -836);
            EXPECT_EQ(got[i].counts[2], 16400);
            // JSON to 1e-3 degC, binary as float32.
            EXPECT_TRUE(got[i].flags & ACCELCAL_READING_TEMPERATURE);
            EXPECT_NEAR(got[i].temp_c, want.temperatureC, 6e-4);
        }
    }
}

// A device with a gyro and a die temperature channel.
StreamInfo withGyro() {
    StreamInfo info{"mpu6050", 1000, true, "cal-1", "streaming", 40, true};
    info.gyro = true;
    return info;
}

// A client of `f`'s server set up by `configure`, connected, and `granted`
// in its info: the server's WATCH reply is in.
Client grantedClient(Fixture& f, const std::function<void(accelcal_client*)>& configure,
                     int accelcal_info::*granted) {
    Client client = newClient(f.path);
    configure(client.get());
    waitConnected(f, client);
    EXPECT_TRUE(f.loop.runUntil([&] {
        accelcal_reading r;
        accelcal_client_read(client.get(), &r, 0);
        return infoOf(client).*granted == 1;
    }));
    return client;
}

// A client of a device with a gyro, in `format`, with raw values and the
// temperature or not, asking for a gyro switch (`ask`), once `granted`.
Client gyroClient(Fixture& f, accelcal_format format, bool raw, bool temp,
                  int (*ask)(accelcal_client*, int), int accelcal_info::*granted) {
    f.server->setInfo(withGyro());
    return grantedClient(
        f,
        [&](accelcal_client* c) {
            ASSERT_EQ(accelcal_client_set_format(c, format), 0);
            ASSERT_EQ(accelcal_client_set_raw(c, raw), 0);
            ASSERT_EQ(accelcal_client_set_temperature(c, temp), 0);
            ASSERT_EQ(ask(c, 1), 0);
        },
        granted);
}

// Issue 24: the gyro, asked for, arrives with the acceleration in JSON and in
// binary (types 6-9), and a client that does not ask sees no gyro.
TEST(Client, GyroIsNegotiatedAndDecodedInBothFormats) {
    for (auto format : {ACCELCAL_FORMAT_JSON, ACCELCAL_FORMAT_BINARY}) {
        for (const bool raw : {false, true}) {
            Fixture f;
            Client client =
                gyroClient(f, format, raw, true, accelcal_client_set_gyro, &accelcal_info::gyro);
            EXPECT_EQ(infoOf(client).has_gyro, 1);

            Publisher publisher(f.loop.get(), *f.server, 20);
            const auto got = f.readSome(client, 20, &publisher);
            ASSERT_EQ(got.size(), 20u);
            for (const accelcal_reading& r : got) {
                const Reading want = reading(r.seq);
                ASSERT_TRUE(want.gyro);
                EXPECT_TRUE(r.flags & ACCELCAL_READING_GYRO);
                EXPECT_EQ(bool(r.flags & ACCELCAL_READING_RAW), raw);
                EXPECT_TRUE(r.flags & ACCELCAL_READING_TEMPERATURE);
                // JSON to 1e-6 rad/s, binary as float32.
                EXPECT_NEAR(r.gx, (*want.gyro)[0], 1e-6);
                EXPECT_NEAR(r.gy, (*want.gyro)[1], 1e-6);
                EXPECT_NEAR(r.gz, (*want.gyro)[2], 1e-6);
                EXPECT_NEAR(r.x, want.corrected[0], 1e-6);
                EXPECT_NEAR(r.temp_c, want.temperatureC, 6e-4);
            }
        }
    }
}

// Protocol minor 4: the gyro uncorrected, asked for, arrives with the gyro
// (which it brings along) in JSON and in binary (types 10-13).
TEST(Client, GyroRawIsNegotiatedAndDecodedInBothFormats) {
    for (auto format : {ACCELCAL_FORMAT_JSON, ACCELCAL_FORMAT_BINARY}) {
        for (const bool raw : {false, true}) {
            SCOPED_TRACE(format * 2 + raw);
            Fixture f;
            Client client = gyroClient(f, format, raw, raw, accelcal_client_set_gyro_raw,
                                       &accelcal_info::gyro_raw);
            EXPECT_EQ(infoOf(client).gyro, 1); // brought along

            Publisher publisher(f.loop.get(), *f.server, 20);
            const auto got = f.readSome(client, 20, &publisher);
            ASSERT_EQ(got.size(), 20u);
            for (const accelcal_reading& r : got) {
                const Reading want = reading(r.seq);
                EXPECT_TRUE(r.flags & ACCELCAL_READING_GYRO);
                EXPECT_TRUE(r.flags & ACCELCAL_READING_GYRO_RAW);
                EXPECT_EQ(bool(r.flags & ACCELCAL_READING_RAW), raw);
                EXPECT_NEAR(r.gx, (*want.gyro)[0], 1e-6);
                EXPECT_NEAR(r.graw_x, want.gyroRaw[0], 1e-6);
                EXPECT_NEAR(r.graw_y, want.gyroRaw[1], 1e-6);
                EXPECT_NEAR(r.graw_z, want.gyroRaw[2], 1e-6);
                EXPECT_EQ(r.gcounts[0], want.gyroCounts[0]);
                EXPECT_EQ(r.gcounts[1], want.gyroCounts[1]);
                EXPECT_EQ(r.gcounts[2], want.gyroCounts[2]);
                if (raw) {
                    EXPECT_EQ(r.counts[1], want.counts[1]);
                    EXPECT_NEAR(r.temp_c, want.temperatureC, 6e-4);
                }
            }
        }
    }
}

TEST(Client, WithoutAGyroTheRawGyroIsNaN) {
    for (auto format : {ACCELCAL_FORMAT_JSON, ACCELCAL_FORMAT_BINARY}) {
        Fixture f; // a device without a gyro: nullopt in every reading
        Client client = grantedClient(
            f,
            [&](accelcal_client* c) {
                ASSERT_EQ(accelcal_client_set_format(c, format), 0);
                ASSERT_EQ(accelcal_client_set_gyro_raw(c, 1), 0);
            },
            &accelcal_info::gyro_raw);
        std::vector<Reading> batch;
        for (uint64_t seq = 1; seq <= 5; ++seq) {
            batch.push_back(reading(seq));
            batch.back().gyro.reset();
        }
        f.server->publish(batch);
        const auto got = f.readSome(client, 5);
        ASSERT_EQ(got.size(), 5u);
        for (const accelcal_reading& r : got) {
            EXPECT_FALSE(r.flags & (ACCELCAL_READING_GYRO | ACCELCAL_READING_GYRO_RAW));
            EXPECT_TRUE(std::isnan(r.graw_x) && std::isnan(r.graw_y) && std::isnan(r.graw_z));
            EXPECT_TRUE(std::isnan(r.gx));
            EXPECT_EQ(r.gcounts[0], 0);
        }
    }
}

// The version of accelcal_client_read() that programs linked against 0.1
// and 0.2 call (LIBACCELCAL_0) fills their struct, 128 bytes, and not one
// byte more, whatever this client asked for.
extern "C" int accelcal_client_read_of_0_2(accelcal_client* client, void* reading, int timeout_ms);
__asm__(".symver accelcal_client_read_of_0_2, accelcal_client_read@LIBACCELCAL_0");

// struct accelcal_reading as libaccelcal 0.2's header declared it.
struct accelcal_reading_0_2 {
    uint64_t seq;
    int64_t t_ns;
    double x, y, z;
    double raw_x, raw_y, raw_z;
    double temp_c;
    int16_t counts[3];
    uint16_t reserved0;
    uint32_t flags;
    uint64_t dropped;
    double gx, gy, gz;
    uint64_t reserved[1];
};

TEST(Client, ProgramsBuiltAgainst02GetTheirShorterReading) {
    constexpr size_t kSize02 = sizeof(accelcal_reading_0_2); // 128 on x86-64 and ARM
    // What it has is where it was; what 0.3 added begins where it ended.
    ASSERT_EQ(offsetof(accelcal_reading, graw_x), kSize02);
    ASSERT_EQ(offsetof(accelcal_reading, dropped), offsetof(accelcal_reading_0_2, dropped));
    ASSERT_EQ(offsetof(accelcal_reading, gz), offsetof(accelcal_reading_0_2, gz));
    Fixture f;
    f.server->setInfo(withGyro());
    Client client = grantedClient(
        f, [](accelcal_client* c) { ASSERT_EQ(accelcal_client_set_gyro_raw(c, 1), 0); },
        &accelcal_info::gyro_raw);
    Publisher publisher(f.loop.get(), *f.server, 3);
    std::vector<std::array<unsigned char, kSize02 + 64>> got;
    f.loop.runUntil([&] {
        std::array<unsigned char, kSize02 + 64> buffer;
        buffer.fill(0xa5);
        while (got.size() < 3 && accelcal_client_read_of_0_2(client.get(), buffer.data(), 0) == 1)
            got.push_back(buffer);
        return got.size() >= 3 && publisher.done();
    });
    ASSERT_EQ(got.size(), 3u);
    for (const auto& buffer : got) {
        accelcal_reading r;
        std::memcpy(&r, buffer.data(), kSize02);
        const Reading want = reading(r.seq);
        EXPECT_NEAR(r.x, want.corrected[0], 1e-6);
        EXPECT_NEAR(r.gz, (*want.gyro)[2], 1e-6);
        EXPECT_TRUE(r.flags & ACCELCAL_READING_GYRO);
        for (size_t i = kSize02; i < buffer.size(); ++i)
            ASSERT_EQ(buffer[i], 0xa5) << "byte " << i << " written past the 0.2 struct";
    }
}

TEST(Client, WithoutAskingThereIsNoGyro) {
    Fixture f;
    f.server->setInfo(withGyro());
    Client client = newClient(f.path);
    waitConnected(f, client);
    EXPECT_EQ(infoOf(client).has_gyro, 1);
    EXPECT_EQ(infoOf(client).gyro, 0);
    Publisher publisher(f.loop.get(), *f.server, 5);
    const auto got = f.readSome(client, 5, &publisher);
    ASSERT_EQ(got.size(), 5u);
    for (const accelcal_reading& r : got) {
        EXPECT_FALSE(r.flags & ACCELCAL_READING_GYRO);
        EXPECT_TRUE(std::isnan(r.gx) && std::isnan(r.gy) && std::isnan(r.gz));
    }
}

TEST(Client, DroppedReadingsAreReportedWithTheGapTheyLeft) {
    TempDir dir;
    EventLoop loop;
    auto server = startServer(loop, dir / "readings.sock", {.queueLimitBytes = 8192});
    Client client = newClient(server->path());
    ASSERT_TRUE(loop.runUntil([&] {
        accelcal_client_connect(client.get(), 0);
        return server->clientCount() == 1 && accelcal_client_is_connected(client.get());
    }));
    // 20000 readings while the client reads nothing: its socket and queue
    // fill, and the server drops for it.
    Publisher publisher(loop.get(), *server, 20000, 100);
    ASSERT_TRUE(loop.runUntil([&] { return publisher.done(); }));
    ASSERT_GT(server->stats().dropped, 0u);

    // DROPPED comes just before the next reading delivered: readings are
    // published one at a time whenever the client has read all it got,
    // until one gets through after the drops.
    uint64_t previous = 0, dropped = 0, count = 0, next = 20001;
    loop.runUntil(
        [&] {
            accelcal_reading r;
            bool any = false;
            while (accelcal_client_read(client.get(), &r, 0) == 1) {
                if (previous) {
                    EXPECT_EQ(r.seq, previous + 1 + r.dropped);
                }
                previous = r.seq;
                dropped += r.dropped;
                ++count;
                any = true;
            }
            if (!any && previous < 20001) {
                const Reading more = reading(next++);
                server->publish(std::span(&more, 1));
            }
            return previous > 20000;
        },
        std::chrono::seconds(20));
    ASSERT_GT(previous, 20000u);
    EXPECT_GT(dropped, 0u);
    EXPECT_EQ(dropped, server->stats().dropped);
    EXPECT_EQ(infoOf(client).dropped, dropped);
    EXPECT_EQ(count + dropped, previous);
}

TEST(Client, ReconnectsWhenTheServerRestarts) {
    Fixture f;
    Client client = newClient(f.path);
    waitConnected(f, client);
    {
        Publisher publisher(f.loop.get(), *f.server, 5);
        EXPECT_EQ(f.readSome(client, 5, &publisher).size(), 5u);
    }
    f.server.reset();
    // The client notices, and retries while nobody listens.
    ASSERT_TRUE(f.loop.runUntil([&] {
        accelcal_reading r;
        EXPECT_EQ(accelcal_client_read(client.get(), &r, 0), 0);
        return !accelcal_client_is_connected(client.get());
    }));
    accelcal_reading r;
    EXPECT_EQ(accelcal_client_read(client.get(), &r, 300), 0);

    f.server = startServer(f.loop, f.path);
    f.server->setCalibration(true, "cal-2");
    waitConnected(f, client);
    Publisher publisher(f.loop.get(), *f.server, 3);
    const auto got = f.readSome(client, 3, &publisher);
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[0].seq, 1u);
    EXPECT_TRUE(got[0].flags & ACCELCAL_READING_CONNECTED);
    EXPECT_FALSE(got[1].flags & ACCELCAL_READING_CONNECTED);
    const accelcal_info info = infoOf(client);
    EXPECT_EQ(info.connections, 2u);
    EXPECT_STREQ(info.calibration_id, "cal-2");
}

TEST(Client, SettingsAreResentAfterAReconnection) {
    Fixture f;
    Client client = newClient(f.path);
    waitConnected(f, client);
    ASSERT_EQ(accelcal_client_set_format(client.get(), ACCELCAL_FORMAT_BINARY), 0);
    ASSERT_EQ(accelcal_client_set_rate(client.get(), 250), 0);
    ASSERT_TRUE(f.loop.runUntil([&] {
        accelcal_reading r;
        accelcal_client_read(client.get(), &r, 0);
        return infoOf(client).decimation == 4;
    }));
    f.server.reset();
    f.server = startServer(f.loop, f.path);
    ASSERT_TRUE(f.loop.runUntil([&] {
        accelcal_reading r;
        accelcal_client_read(client.get(), &r, 0);
        return infoOf(client).connections == 2 && infoOf(client).decimation == 4;
    }));
    Publisher publisher(f.loop.get(), *f.server, 40);
    const auto got = f.readSome(client, 10, &publisher);
    ASSERT_EQ(got.size(), 10u);
    EXPECT_EQ(infoOf(client).format, ACCELCAL_FORMAT_BINARY);
    EXPECT_EQ(got[9].seq - got[8].seq, 4u);
}

TEST(Client, TheFdWakesTheCallersLoopAndStaysTheSameAcrossReconnections) {
    Fixture f;
    Client client = newClient(f.path);
    const int fd = accelcal_client_get_fd(client.get());
    ASSERT_GE(fd, 0);
    size_t count = 0;
    auto pump = [&] {
        pollfd p{fd, POLLIN, 0};
        const bool readable = ::poll(&p, 1, 0) == 1;
        accelcal_reading r;
        size_t before = count;
        while (accelcal_client_read(client.get(), &r, 0) == 1)
            ++count;
        // Nothing to do unless the fd said so: the caller may sleep on it.
        if (!readable) {
            EXPECT_EQ(count, before);
        }
    };
    Publisher publisher(f.loop.get(), *f.server, 200);
    ASSERT_TRUE(f.loop.runUntil([&] {
        pump();
        return publisher.done() && count == 200;
    }));
    f.server.reset();
    f.server = startServer(f.loop, f.path);
    ASSERT_TRUE(f.loop.runUntil([&] {
        pump();
        return accelcal_client_is_connected(client.get()) == 1;
    }));
    Publisher again(f.loop.get(), *f.server, 50);
    ASSERT_TRUE(f.loop.runUntil([&] {
        pump();
        return again.done() && count == 250;
    }));
    EXPECT_EQ(accelcal_client_get_fd(client.get()), fd);
}

TEST(Client, AddressComesFromTheEnvironment) {
    setenv("ACCELCAL_SOCKET", "/tmp/elsewhere.sock", 1);
    Client fromEnv(accelcal_client_new(nullptr));
    unsetenv("ACCELCAL_SOCKET");
    Client byDefault(accelcal_client_new(nullptr));
    ASSERT_TRUE(fromEnv && byDefault);
    EXPECT_STREQ(accelcal_client_get_address(fromEnv.get()), "/tmp/elsewhere.sock");
    EXPECT_STREQ(accelcal_client_get_address(byDefault.get()), ACCELCAL_DEFAULT_SOCKET);
    EXPECT_EQ(accelcal_client_new("tcp:nohost"), nullptr);
    EXPECT_EQ(errno, EINVAL);
    EXPECT_EQ(accelcal_client_new(std::string(300, 'a').c_str()), nullptr);
    EXPECT_EQ(errno, ENAMETOOLONG);
}

TEST(Client, ConnectReportsWhyAndReconnectOffIsFinal) {
    TempDir dir;
    Client client = newClient(dir / "nobody.sock");
    EXPECT_EQ(accelcal_client_connect(client.get(), 250), -ENOENT);
    ASSERT_EQ(accelcal_client_set_reconnect(client.get(), 0), 0);
    accelcal_reading r;
    EXPECT_EQ(accelcal_client_read(client.get(), &r, 1000), -ENOENT);
}

TEST(Client, NumbersIgnoreTheApplicationsLocale) {
    Fixture f;
    const std::string saved = std::setlocale(LC_ALL, nullptr);
    ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr) << "locales-all is needed";
    Client client = newClient(f.path);
    ASSERT_EQ(accelcal_client_set_rate(client.get(), 12.5), 0); // "12.5", never "12,5"
    waitConnected(f, client);
    const bool granted = f.loop.runUntil([&] {
        accelcal_reading r;
        accelcal_client_read(client.get(), &r, 0);
        return infoOf(client).decimation == 80;
    });
    Publisher publisher(f.loop.get(), *f.server, 80);
    const auto got = f.readSome(client, 1, &publisher);
    std::setlocale(LC_ALL, saved.c_str());
    EXPECT_TRUE(granted);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_DOUBLE_EQ(got[0].z, 9.80665);
}

#if !ACCELCAL_ASAN
// The server runs on its own thread; this thread only reads, blocking.
TEST(Client, BlockingReadsAllocateNothingPerReading) {
    TempDir dir;
    const std::string path = dir / "readings.sock";
    std::atomic<bool> listening = false, stop = false, go = false;
    std::thread serverThread([&] {
        EventLoop loop;
        auto server = startServer(loop, path);
        listening = true;
        loop.runUntil([&] { return go.load() || stop.load(); });
        Publisher publisher(loop.get(), *server, 2000);
        loop.runUntil([&] { return stop.load(); }, std::chrono::seconds(60));
    });
    while (!listening)
        std::this_thread::yield();

    Client client = newClient(path);
    ASSERT_EQ(accelcal_client_set_raw(client.get(), 1), 0);
    ASSERT_EQ(accelcal_client_connect(client.get(), 10000), 0);
    go = true;
    accelcal_reading r;
    ASSERT_EQ(accelcal_client_read(client.get(), &r, 10000), 1);
    counting = true;
    uint64_t last = r.seq;
    size_t count = 1;
    while (last < 2000 && accelcal_client_read(client.get(), &r, 10000) == 1) {
        EXPECT_EQ(r.seq, last + 1);
        last = r.seq;
        ++count;
    }
    counting = false;
    stop = true;
    serverThread.join();
    EXPECT_EQ(count, 2000u);
    EXPECT_EQ(allocations, 0u);
}
#endif

// ---- a hostile peer --------------------------------------------------------

// Listens at a path and, on the first connection, writes `script` and then
// whatever `more` returns, from its own thread (blocking writes: the client
// reads at its own pace).
class Peer {
public:
    explicit Peer(const std::string& path) : path_(path) {
        listen_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
        EXPECT_EQ(bind(listen_, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
        EXPECT_EQ(::listen(listen_, 4), 0);
    }
    ~Peer() {
        if (thread_.joinable())
            thread_.join();
        close(listen_);
        unlink(path_.c_str());
    }
    // Serves `connections` connections, writing one script to each.
    void serve(std::vector<std::string> scripts) {
        thread_ = std::thread([this, scripts = std::move(scripts)] {
            for (const auto& script : scripts) {
                const int fd = accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
                if (fd < 0)
                    return;
                size_t sent = 0;
                while (sent < script.size()) {
                    const ssize_t n =
                        send(fd, script.data() + sent, script.size() - sent, MSG_NOSIGNAL);
                    if (n <= 0)
                        break;
                    sent += size_t(n);
                }
                // Let the client read it all before it sees the end.
                char sink[256];
                shutdown(fd, SHUT_WR);
                while (recv(fd, sink, sizeof(sink), 0) > 0) {
                }
                close(fd);
            }
        });
    }

private:
    std::string path_;
    int listen_ = -1;
    std::thread thread_;
};

constexpr std::string_view kHello =
    R"({"class":"HELLO","proto":1,"proto_minor":7,"device":"mpu6050","rate_hz":50,)"
    R"("units":"m/s^2","clock":"realtime","calibrated":false,"calibration_id":null,)"
    R"("format":"json","raw":false,"decimation":1,"from_the_future":{"a":[1,{"b":null}]}})"
    "\n";

std::string accelLine(uint64_t seq, std::string_view extra = "") {
    return R"({"class":"ACCEL","seq":)" + std::to_string(seq) +
           R"(,"t_ns":1,"x":0.5,"y":-0.25,"z":9.75)" + std::string(extra) + "}\n";
}

std::string binaryRecord(uint8_t type, std::string body, char magic = 'C') {
    std::string record = {'A', magic, 1, char(type), 0, 0, 0, 0};
    const size_t length = 8 + body.size();
    record[4] = char(length & 0xff);
    record[5] = char(length >> 8);
    return record + body;
}

std::string binaryAccel(uint64_t seq) {
    std::string body(28, '\0');
    for (int i = 0; i < 8; ++i)
        body[i] = char(seq >> (8 * i));
    const float xyz[3] = {1.0f, 2.0f, 3.0f};
    std::memcpy(&body[16], xyz, sizeof(xyz)); // little-endian hosts only (all we build for)
    return binaryRecord(1, body);
}

// Everything the peer sends until `want` readings came or the peer closed.
std::vector<accelcal_reading> readAll(const Client& client, size_t want) {
    std::vector<accelcal_reading> got;
    accelcal_reading r;
    while (got.size() < want && accelcal_client_read(client.get(), &r, 5000) == 1)
        got.push_back(r);
    return got;
}

TEST(ClientAgainstAHostilePeer, SkipsWhatItDoesNotKnowAndBoundsWhatItHolds) {
    TempDir dir;
    Peer peer(dir / "peer.sock");
    std::string script(kHello);
    script += accelLine(1, R"(,"temp_c":21.5,"future":{"deep":[[[["x"]]]]},"note":"\u00e9\ud83d")");
    script += std::string(1 << 20, 'x') + "\n"; // a megabyte line
    script += "not json at all\n";
    script += R"({"class":"ACCEL","seq":"two","t_ns":1,"x":1,"y":2,"z":3})"
              "\n"; // wrong type
    script += R"({"class":"X","a":)" + std::string(100, '[') + std::string(100, ']') + "}\n";
    script += R"({"class":"NEWCLASS","x":1})"
              "\n";
    script += R"({"class":"DEVICE","device":"mpu\u001b[31m\u0007","state":"no-device",)"
              R"("temperature":true})"
              "\n";
    script += R"({"class":"DROPPED","count":5})"
              "\n";
    script += accelLine(8);
    peer.serve({script});

    Client client = newClient(dir / "peer.sock");
    ASSERT_EQ(accelcal_client_set_reconnect(client.get(), 0), 0);
    const auto got = readAll(client, 10);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].seq, 1u);
    EXPECT_TRUE(got[0].flags & ACCELCAL_READING_TEMPERATURE);
    EXPECT_DOUBLE_EQ(got[0].temp_c, 21.5);
    EXPECT_DOUBLE_EQ(got[0].z, 9.75);
    EXPECT_EQ(got[1].seq, 8u);
    EXPECT_EQ(got[1].dropped, 5u);
    EXPECT_TRUE(got[1].flags & ACCELCAL_READING_INFO_CHANGED);
    const accelcal_info info = infoOf(client);
    EXPECT_EQ(info.proto_minor, 7);
    EXPECT_STREQ(info.device, "mpu?[31m?"); // no escape sequence reaches a terminal
    EXPECT_STREQ(info.state, "no-device");
    EXPECT_EQ(info.has_temperature, 1);  // DEVICE says it; HELLO (kHello) did not
    EXPECT_EQ(info.protocol_errors, 4u); // the long line, not JSON, the wrong type, too deep
    accelcal_reading r;
    EXPECT_EQ(accelcal_client_read(client.get(), &r, 5000), -ECONNRESET);
}

TEST(ClientAgainstAHostilePeer, BinaryRecordsOfUnknownTypesAreSkippedAndBadFramingReconnects) {
    TempDir dir;
    Peer peer(dir / "peer.sock");
    std::string first(kHello);
    first += R"({"class":"WATCH","format":"binary","raw":false,"decimation":1,"rate_hz":50})"
             "\n";
    first += binaryAccel(1);
    first += binaryRecord(42, std::string(40, '\x7f')); // a newer record type
    first += binaryRecord(3, std::string(65527, ' '));  // a text record larger than the buffer
    first += binaryRecord(3, R"({"class":"DROPPED","count":2})");
    first += binaryAccel(4);
    first += binaryRecord(1, std::string(28, '\0'), 'X'); // framing lost
    first += binaryAccel(5);                              // never trusted
    std::string second(kHello);
    second += accelLine(100);
    peer.serve({first, second});

    Client client = newClient(dir / "peer.sock");
    const auto got = readAll(client, 3);
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[0].seq, 1u);
    EXPECT_FLOAT_EQ(float(got[0].y), 2.0f);
    EXPECT_EQ(got[1].seq, 4u);
    EXPECT_EQ(got[1].dropped, 2u);
    EXPECT_EQ(got[2].seq, 100u);
    EXPECT_TRUE(got[2].flags & ACCELCAL_READING_CONNECTED);
    const accelcal_info info = infoOf(client);
    EXPECT_EQ(info.connections, 2u);
    EXPECT_EQ(info.format, ACCELCAL_FORMAT_JSON);
    EXPECT_EQ(info.protocol_errors, 2u); // the oversized text, the bad magic
}

TEST(ClientAgainstAHostilePeer, AnUnknownProtocolVersionIsRefused) {
    TempDir dir;
    Peer peer(dir / "peer.sock");
    peer.serve({R"({"class":"HELLO","proto":2})"
                "\n" +
                accelLine(1)});
    Client client = newClient(dir / "peer.sock");
    EXPECT_EQ(accelcal_client_connect(client.get(), 5000), -EPROTONOSUPPORT);
    accelcal_reading r;
    EXPECT_EQ(accelcal_client_read(client.get(), &r, 0), -EPROTONOSUPPORT);
    EXPECT_EQ(infoOf(client).proto, 2);
}

} // namespace
} // namespace accel
