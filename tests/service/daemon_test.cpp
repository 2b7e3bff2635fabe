// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The daemon as one piece: Daemon::create with a scripted sample source, a
 * private dbus-daemon, the readings socket and a NOTIFY_SOCKET, all real, on
 * one sd-event loop that the test runs.  What is checked is what systemd, a
 * socket client and a D-Bus caller see.
 */
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <systemd/sd-bus.h>
#include <unistd.h>

#include "../store/store_test_support.h"
#include "api.h"
#include "base/sd_ptr.h"
#include "scripted_source.h"
#include "service/config_reload.h"
#include "service/daemon.h"
#include "stream_test_util.h"

extern char** environ;

namespace accel {
namespace {

using testing::EventLoop;
using testing::Script;
using testing::TestClient;
using namespace std::chrono_literals;

// A private message bus (tests/bus/test-bus.conf) at `dir`/bus.  Up once
// dbus-daemon prints its address: it does so after listen(), whereas the
// socket file appears at bind(), and a client connecting in between is
// refused (seen under load in CI).
class PrivateBus {
public:
    explicit PrivateBus(const std::string& dir) : path_(dir + "/bus") {
        const char* conf = std::getenv("ACCELCAL_TEST_BUS_CONF");
        std::string config = std::string("--config-file=") + (conf ? conf : "test-bus.conf");
        std::string address = "--address=unix:path=" + path_;
        std::string printAddress = "--print-address=" + std::to_string(kAddressFd);
        std::vector<char*> argv{const_cast<char*>("dbus-daemon"),
                                config.data(),
                                address.data(),
                                printAddress.data(),
                                const_cast<char*>("--nofork"),
                                const_cast<char*>("--nopidfile"),
                                nullptr};
        int pipeFds[2];
        if (pipe2(pipeFds, O_CLOEXEC) != 0)
            return;
        UniqueFd readEnd(pipeFds[0]), writeEnd(pipeFds[1]);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_adddup2(&actions, writeEnd.get(), kAddressFd);
        if (posix_spawnp(&pid_, "dbus-daemon", &actions, nullptr, argv.data(), environ) != 0)
            pid_ = -1;
        posix_spawn_file_actions_destroy(&actions);
        writeEnd.reset();
        std::string printed;
        pollfd readable{readEnd.get(), POLLIN, 0};
        while (pid_ > 0 && printed.find('\n') == std::string::npos &&
               poll(&readable, 1, 5000) == 1) {
            char buf[256];
            ssize_t n = read(readEnd.get(), buf, sizeof(buf));
            if (n <= 0)
                break;
            printed.append(buf, size_t(n));
        }
        listening_ = printed.find('\n') != std::string::npos;
    }
    ~PrivateBus() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            waitpid(pid_, nullptr, 0);
        }
    }
    bool up() const { return pid_ > 0 && listening_; }
    std::string address() const { return "unix:path=" + path_; }

private:
    static constexpr int kAddressFd = 3;
    std::string path_;
    pid_t pid_ = -1;
    bool listening_ = false;
};

// What systemd would receive on NOTIFY_SOCKET.
class NotifyReceiver {
public:
    explicit NotifyReceiver(const std::string& dir) : path_(dir + "/notify.sock") {
        fd_.reset(socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::strncpy(address.sun_path, path_.c_str(), sizeof(address.sun_path) - 1);
        if (bind(fd_.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0)
            fd_.reset();
        setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    }
    ~NotifyReceiver() { unsetenv("NOTIFY_SOCKET"); }
    bool valid() const { return fd_.valid(); }

    // Reads every datagram waiting; returns true if any line is `line`.
    bool has(const std::string& line) {
        char buf[4096];
        ssize_t n;
        while ((n = recv(fd_.get(), buf, sizeof(buf), 0)) > 0)
            messages_.emplace_back(buf, size_t(n));
        for (const std::string& m : messages_)
            for (size_t at = 0; at < m.size();) {
                size_t end = m.find('\n', at);
                if (end == std::string::npos)
                    end = m.size();
                if (m.compare(at, end - at, line) == 0)
                    return true;
                at = end + 1;
            }
        return false;
    }
    const std::vector<std::string>& messages() const { return messages_; }

private:
    std::string path_;
    UniqueFd fd_;
    std::vector<std::string> messages_;
};

std::vector<Sample> samples(std::initializer_list<std::array<int16_t, 3>> counts,
                            int64_t firstNs = 1'000'000'000, int64_t periodNs = 20'000'000) {
    std::vector<Sample> out;
    for (const auto& c : counts) {
        Sample s;
        s.counts = c;
        s.timestampNs = firstNs + int64_t(out.size()) * periodNs;
        out.push_back(s);
    }
    return out;
}

class DaemonTest : public ::testing::Test {
protected:
    void SetUp() override {
        // As in accelcald's main(): signals reach the loop through signalfd.
        sigset_t signals;
        sigemptyset(&signals);
        sigaddset(&signals, SIGHUP);
        ASSERT_EQ(sigprocmask(SIG_BLOCK, &signals, nullptr), 0);
        char pattern[] = "/tmp/accelcal-service-XXXXXX";
        ASSERT_NE(mkdtemp(pattern), nullptr);
        dir_ = pattern;
        bus_.emplace(dir_);
        ASSERT_TRUE(bus_->up()) << "dbus-daemon did not start";
        notify_.emplace(dir_);
        ASSERT_TRUE(notify_->valid());
        config_.socketPath = dir_ + "/readings.sock";
        config_.calibrationPath = dir_ + "/calibration.conf";
        config_.bus = bus_->address();
        config_.logLevel = "warning";
    }
    void TearDown() override {
        client_.reset();
        daemon_.reset();
        notify_.reset();
        bus_.reset();
        std::filesystem::remove_all(dir_);
    }

    void start() {
        Result<std::unique_ptr<Daemon>> d =
            Daemon::create(loop_.get(), CommandLine{}, config_,
                           [this](const SourceConfig& c) { return script_.open(c); });
        ASSERT_TRUE(d) << d.error().message;
        daemon_ = std::move(*d);
    }

    // Starts the daemon, connects a client and streams one sample to it.
    void startStreaming() {
        start();
        ASSERT_NE(script_.current, nullptr);
        client_.emplace(config_.socketPath);
        ASSERT_TRUE(client_->connected());
        ASSERT_TRUE(waitFor(*client_, "HELLO"));
        script_.current->push(samples({{0, 0, 16384}}));
        ASSERT_TRUE(waitFor(*client_, "ACCEL"));
    }

    // The next JSON line of `class` on `client`, running the loop meanwhile.
    std::optional<nlohmann::json> waitFor(TestClient& client, const std::string& cls,
                                          std::chrono::milliseconds limit = 5s) {
        std::optional<nlohmann::json> found;
        loop_.runUntil(
            [&] {
                // Drained as systemd would: a full datagram queue (ten by
                // default) would block the daemon's next sd_notify.
                notify_->has("");
                client.poll();
                while (auto j = client.nextJson())
                    if (j->is_object() && j->value("class", "") == cls) {
                        found = *j;
                        return true;
                    }
                return false;
            },
            limit);
        return found;
    }

    // A Sensor property read over the bus, asynchronously so that the
    // daemon's loop (the same one) can answer.
    template <typename T>
    std::optional<T> sensorProperty(const char* name, const char* type) {
        sd_bus* raw = nullptr;
        if (sd_bus_new(&raw) < 0)
            return std::nullopt;
        SdBusPtr bus(raw);
        if (sd_bus_set_address(bus.get(), bus_->address().c_str()) < 0 ||
            sd_bus_set_bus_client(bus.get(), 1) < 0 || sd_bus_start(bus.get()) < 0 ||
            sd_bus_attach_event(bus.get(), loop_.get(), 0) < 0)
            return std::nullopt;
        struct Pending {
            std::optional<T> value;
            bool done = false;
            const char* type;
        } pending{std::nullopt, false, type};
        auto onReply = [](sd_bus_message* m, void* userdata, sd_bus_error*) -> int {
            auto* p = static_cast<Pending*>(userdata);
            p->done = true;
            if (sd_bus_message_is_method_error(m, nullptr))
                return 0;
            if (sd_bus_message_enter_container(m, 'v', p->type) < 0)
                return 0;
            if constexpr (std::is_same_v<T, std::string>) {
                const char* s = nullptr;
                if (sd_bus_message_read_basic(m, 's', &s) >= 0)
                    p->value = s;
            } else {
                T v{};
                if (sd_bus_message_read_basic(m, p->type[0], &v) >= 0)
                    p->value = v;
            }
            return 0;
        };
        sd_bus_slot* slot = nullptr;
        if (sd_bus_call_method_async(bus.get(), &slot, api::kBusName, api::kObjectPath,
                                     "org.freedesktop.DBus.Properties", "Get", onReply, &pending,
                                     "ss", api::kSensorInterface, name) < 0)
            return std::nullopt;
        SdBusSlotPtr owned(slot);
        loop_.runUntil([&] { return pending.done; }, 5s);
        owned.reset();
        sd_bus_detach_event(bus.get());
        return pending.value;
    }

    // A Save or Reset as the session asks for it, run to its completion.
    Result<void> commit(const CalibrationRecord& record) {
        std::optional<Result<void>> result;
        daemon_->commitCalibration(record, [&](Result<void> r) { result = std::move(r); });
        if (!loop_.runUntil([&] { return result.has_value(); }, 10s))
            return fail(-ETIMEDOUT, "the commit did not complete");
        return *result;
    }
    Result<void> reset() {
        std::optional<Result<void>> result;
        daemon_->resetCalibration([&](Result<void> r) { result = std::move(r); });
        if (!loop_.runUntil([&] { return result.has_value(); }, 10s))
            return fail(-ETIMEDOUT, "the reset did not complete");
        return *result;
    }

    // The corrected reading of one sample pushed now (true counts: as the
    // chip reads with its factory offsets).
    std::optional<std::array<double, 3>> readingOf(std::array<int16_t, 3> counts) {
        if (!script_.current || !client_)
            return std::nullopt;
        script_.current->push(samples({counts}, 5'000'000'000 + int64_t(++pushed_) * 20'000'000));
        std::optional<nlohmann::json> a = waitFor(*client_, "ACCEL");
        if (!a)
            return std::nullopt;
        return std::array<double, 3>{(*a)["x"].get<double>(), (*a)["y"].get<double>(),
                                     (*a)["z"].get<double>()};
    }

    std::string dir_;
    unsigned pushed_ = 0;
    std::optional<PrivateBus> bus_;
    std::optional<NotifyReceiver> notify_;
    EventLoop loop_;
    Script script_;
    DaemonConfig config_;
    std::unique_ptr<Daemon> daemon_;
    std::optional<TestClient> client_;
};

TEST(ConfigReload, KeepsTheStartOnlySettingsAndTakesTheRest) {
    DaemonConfig running;
    DaemonConfig file;
    file.uri = "ip:elsewhere";
    file.metricsDirectory = "/run/metrics";
    file.rateHz = 200;
    file.refineOffset = true;
    const ConfigReload reload = reloadConfig(running, file);
    EXPECT_EQ(reload.config.uri, running.uri);
    EXPECT_EQ(reload.config.metricsDirectory, running.metricsDirectory);
    EXPECT_EQ(reload.config.rateHz, 200);
    EXPECT_TRUE(reload.config.refineOffset);
    EXPECT_EQ(reload.deferred, (std::vector<std::string_view>{"uri", "metrics-dir"}));
}

TEST_F(DaemonTest, SamplesReachTheSocketAsCountsTimesScale) {
    start();
    ASSERT_NE(script_.current, nullptr);
    TestClient client(config_.socketPath);
    ASSERT_TRUE(client.connected());
    std::optional<nlohmann::json> hello = waitFor(client, "HELLO");
    ASSERT_TRUE(hello);
    EXPECT_EQ((*hello)["device"], "mpu6050");

    script_.current->push(samples({{100, -200, 16384}, {0, 0, -16384}}));
    std::optional<nlohmann::json> first = waitFor(client, "ACCEL");
    ASSERT_TRUE(first);
    EXPECT_NEAR((*first)["x"].get<double>(), 100 * 0.000598, 1e-6);
    EXPECT_NEAR((*first)["y"].get<double>(), -200 * 0.000598, 1e-6);
    EXPECT_NEAR((*first)["z"].get<double>(), 16384 * 0.000598, 1e-6);
    EXPECT_EQ((*first)["t_ns"].get<int64_t>(), 1'000'000'000);
    std::optional<nlohmann::json> second = waitFor(client, "ACCEL");
    ASSERT_TRUE(second);
    EXPECT_EQ((*second)["seq"].get<uint64_t>(), (*first)["seq"].get<uint64_t>() + 1);
    EXPECT_NEAR((*second)["z"].get<double>(), -16384 * 0.000598, 1e-6);
}

TEST_F(DaemonTest, MountMatrixRotatesReadingsWhenAsked) {
    script_.info.mountMatrix = {0, 1, 0, -1, 0, 0, 0, 0, 1};
    config_.applyMountMatrix = true;
    start();
    ASSERT_NE(script_.current, nullptr);
    TestClient client(config_.socketPath);
    ASSERT_TRUE(waitFor(client, "HELLO"));
    script_.current->push(samples({{1000, 2000, 3000}}));
    std::optional<nlohmann::json> a = waitFor(client, "ACCEL");
    ASSERT_TRUE(a);
    EXPECT_NEAR((*a)["x"].get<double>(), 2000 * 0.000598, 1e-6);
    EXPECT_NEAR((*a)["y"].get<double>(), -1000 * 0.000598, 1e-6);
    EXPECT_NEAR((*a)["z"].get<double>(), 3000 * 0.000598, 1e-6);
}

TEST_F(DaemonTest, ReadyOnceTheFirstSamplesArrive) {
    start();
    ASSERT_NE(script_.current, nullptr);
    EXPECT_FALSE(notify_->has("READY=1")) << "ready before the device delivered anything";
    // Opened, nothing delivered yet: not "streaming" (issue 26).
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "waiting-for-samples");
    script_.current->push(samples({{0, 0, 16384}}));
    EXPECT_TRUE(loop_.runUntil([&] { return notify_->has("READY=1"); }, 5s));
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "streaming");
}

TEST_F(DaemonTest, ReadyWithoutADeviceInStateNoDevice) {
    // A board without the sensor: ready once the bus name and the socket
    // are up, or activation would time out.
    script_.present = false;
    start();
    EXPECT_TRUE(loop_.runUntil([&] { return notify_->has("READY=1"); }, 5s));
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "no-device");
    TestClient client(config_.socketPath);
    ASSERT_TRUE(client.connected());
    EXPECT_TRUE(waitFor(client, "HELLO"));
}

TEST_F(DaemonTest, ABrokenDeviceIsReadyInStateError) {
    script_.present = false;
    script_.absent = Error{-EINVAL, "Device mpu6050: in_accel_scale 1e+308 is not one of ..."};
    start();
    EXPECT_TRUE(loop_.runUntil([&] { return notify_->has("READY=1"); }, 5s));
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "error");
}

TEST_F(DaemonTest, AMeasuredRateReachesSampleRateAndTheSocket) {
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    TestClient& client = *client_;
    EXPECT_EQ(sensorProperty<double>("SampleRate", "d"), 50.0); // the rate asked for

    // The source found that the driver delivers 48/s.
    script_.current->mutableInfo().rateHz = 48;
    script_.current->push(samples({{0, 0, 16384}}, 2'000'000'000));
    std::optional<nlohmann::json> device = waitFor(client, "DEVICE");
    ASSERT_TRUE(device);
    EXPECT_EQ((*device)["rate_hz"].get<double>(), 48);
    EXPECT_EQ(sensorProperty<double>("SampleRate", "d"), 48.0);
}

TEST_F(DaemonTest, LostDeviceIsAStateAndTheSourceIsReopened) {
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    TestClient& client = *client_;

    script_.present = false;
    script_.current->failWith(Error{-ENODEV, "Device mpu6050 (local:) went away"});
    std::optional<nlohmann::json> gone = waitFor(client, "DEVICE");
    ASSERT_TRUE(gone);
    EXPECT_EQ((*gone)["state"], "no-device");
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "no-device");

    // Absent for a second: retried with a backoff, never in a busy loop.
    const unsigned before = script_.opens;
    loop_.runUntil([] { return false; }, 1s);
    EXPECT_GE(script_.opens - before, 1u);
    EXPECT_LE(script_.opens - before, 4u);

    script_.present = true;
    ASSERT_TRUE(loop_.runUntil([&] { return script_.current != nullptr; }, 10s));
    // Back, but nothing flows yet: the state says what the daemon waits for,
    // on D-Bus, to a connected client and to one that connects now.
    std::optional<nlohmann::json> back = waitFor(client, "DEVICE");
    ASSERT_TRUE(back);
    EXPECT_EQ((*back)["state"], "waiting-for-samples");
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "waiting-for-samples");
    TestClient between(config_.socketPath);
    ASSERT_TRUE(between.connected());
    std::optional<nlohmann::json> hello = waitFor(between, "HELLO");
    ASSERT_TRUE(hello);
    EXPECT_EQ((*hello)["state"], "waiting-for-samples");

    script_.current->push(samples({{1, 2, 3}}));
    std::optional<nlohmann::json> flowing = waitFor(client, "DEVICE");
    ASSERT_TRUE(flowing);
    EXPECT_EQ((*flowing)["state"], "streaming");
    EXPECT_TRUE(waitFor(client, "ACCEL"));
    EXPECT_EQ(sensorProperty<std::string>("State", "s"), "streaming");
}

// A fitted record: S = I, O = 100.4, -37 and 3 counts at +-2 g.
CalibrationRecord fittedRecord() {
    CalibrationRecord r = test::sampleRecord();
    r.model.S.setIdentity();
    r.model.O << 100.4 * 0.000598, -37 * 0.000598, 3 * 0.000598;
    return r;
}

void expectCorrected(const std::optional<std::array<double, 3>>& got,
                     std::array<double, 3> wantCounts) {
    ASSERT_TRUE(got);
    for (size_t i = 0; i < 3; ++i)
        EXPECT_NEAR((*got)[i], wantCounts[i] * 0.000598, 2e-6) << "axis " << i;
}

std::string fileText(const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const std::array<int32_t, 3> kFactory{-2915, 1601, 1235};

TEST_F(DaemonTest, HardwareOffsetsGoToTheRegistersAreRestoredAndReset) {
    script_.factory = kFactory;
    script_.powerCycle();
    config_.hardwareOffsets = true;
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    EXPECT_EQ(script_.registerWrites, 0u) << "nothing to write before a Save";

    ASSERT_TRUE(commit(fittedRecord()));
    // -12.55, 4.625 and -0.375 units of 8 counts, in steps of two: bit 0
    // stays the chip's.
    EXPECT_EQ(script_.registers, (std::array<int32_t, 3>{-2915 - 12, 1601 + 4, 1235}));
    const std::string stored = fileText(config_.calibrationPath);
    EXPECT_NE(stored.find("[hardware-offsets]\n"), std::string::npos) << stored;
    EXPECT_NE(stored.find("factory = -2915 1601 1235\n"), std::string::npos) << stored;
    EXPECT_NE(stored.find("written = -2927 1605 1235\n"), std::string::npos) << stored;
    // The chip now removes 96 and -32 counts; accelcald the rest.
    expectCorrected(readingOf({1000, 2000, 16384}), {1000 - 100.4, 2000 + 37, 16384 - 3});

    // A power cycle resets the registers; the next start restores them.
    client_.reset();
    daemon_.reset();
    script_.powerCycle();
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    EXPECT_EQ(script_.registers, (std::array<int32_t, 3>{-2927, 1605, 1235}));
    expectCorrected(readingOf({-500, 0, -16384}), {-500 - 100.4, 37, -16384 - 3});

    // And so does the device coming back.
    script_.powerCycle();
    const unsigned opens = script_.opens;
    script_.current->failWith(Error{-ENODEV, "Device mpu6050 (local:) went away"});
    ASSERT_TRUE(loop_.runUntil(
        [&] { return script_.current && script_.current->started() && script_.opens > opens; },
        10s));
    EXPECT_EQ(script_.registers, (std::array<int32_t, 3>{-2927, 1605, 1235}));
    expectCorrected(readingOf({0, 0, 0}), {-100.4, 37, -3});

    // Reset: the factory values back, the store gone, readings raw.
    ASSERT_TRUE(reset());
    EXPECT_EQ(script_.registers, kFactory);
    EXPECT_FALSE(std::filesystem::exists(config_.calibrationPath));
    expectCorrected(readingOf({1000, 2000, 16384}), {1000, 2000, 16384});
}

TEST_F(DaemonTest, HardwareOffsetsAreOffByDefault) {
    script_.factory = kFactory;
    script_.powerCycle();
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    ASSERT_TRUE(commit(fittedRecord()));
    EXPECT_EQ(script_.registerWrites, 0u);
    EXPECT_EQ(script_.registers, kFactory);
    EXPECT_EQ(fileText(config_.calibrationPath).find("hardware"), std::string::npos);
    expectCorrected(readingOf({1000, 2000, 16384}), {1000 - 100.4, 2000 + 37, 16384 - 3});
}

TEST_F(DaemonTest, TurnedOffTheRegistersGoBackAndTheOffsetStaysRight) {
    // A store made with hardware offsets, and the setting turned off since.
    CalibrationRecord record = fittedRecord();
    record.model.O << 4.4 * 0.000598, -5 * 0.000598, 3 * 0.000598;
    record.hardwareOffsets = HardwareOffsets{kFactory, {-2927, 1605, 1235}};
    ASSERT_TRUE(saveCalibration(config_.calibrationPath, record));
    script_.factory = kFactory;
    script_.registers = record.hardwareOffsets->written; // no power cycle since
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    EXPECT_EQ(script_.registers, kFactory);
    // accelcald now applies the whole offset itself.
    expectCorrected(readingOf({1000, 2000, 16384}), {1000 - 100.4, 2000 + 37, 16384 - 3});
}

TEST_F(DaemonTest, ASaveMadeWithOffsetRegistersInPlaceCountsThem) {
    // The poses of a recalibration were captured with the registers at the
    // previous Save's values: the new fit's O is relative to them.
    script_.factory = kFactory;
    script_.powerCycle();
    config_.hardwareOffsets = true;
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    ASSERT_TRUE(commit(fittedRecord()));
    CalibrationRecord again = fittedRecord();
    again.id = "fedcba9876543210fedcba9876543210";
    again.model.O << 4.4 * 0.000598, -5 * 0.000598, 3 * 0.000598; // what is left: same device
    ASSERT_TRUE(commit(again));
    EXPECT_EQ(script_.registers, (std::array<int32_t, 3>{-2927, 1605, 1235}));
    expectCorrected(readingOf({1000, 2000, 16384}), {1000 - 100.4, 2000 + 37, 16384 - 3});
}

TEST_F(DaemonTest, TheRefillFollowsTheMostDemandingClientWithHysteresis) {
    config_.rateHz = 1000;
    ASSERT_NO_FATAL_FAILURE(startStreaming());
    // Before the first buffer: the default, 40 ms.
    ASSERT_FALSE(script_.refillLatencies.empty());
    EXPECT_EQ(script_.refillLatencies.front(), 40ms);
    EXPECT_EQ(script_.refillLatencies.back(), 40ms);

    std::optional<TestClient> fast(std::in_place, config_.socketPath);
    ASSERT_TRUE(waitFor(*fast, "HELLO"));
    fast->send("{\"cmd\":\"watch\",\"latency_ms\":2}\n");
    std::optional<nlohmann::json> watch = waitFor(*fast, "WATCH");
    ASSERT_TRUE(watch);
    EXPECT_EQ((*watch)["latency_ms"], 2);
    EXPECT_EQ(script_.refillLatencies.back(), 2ms); // at once

    // It leaves: the default again only after the hysteresis.
    const size_t calls = script_.refillLatencies.size();
    fast.reset();
    loop_.runUntil([] { return false; }, 500ms);
    EXPECT_EQ(script_.refillLatencies.size(), calls);
    EXPECT_TRUE(loop_.runUntil([&] { return script_.refillLatencies.back() == 40ms; }, 5s));
}

} // namespace
} // namespace accel
