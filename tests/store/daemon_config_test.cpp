// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <fstream>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "store/daemon_config.h"
#include "store_test_support.h"

namespace accel {
namespace {

TEST(DaemonConfig, EmptyFileGivesDefaults) {
    auto config = parseDaemonConfig("", "accelcald.conf");
    ASSERT_TRUE(config) << config.error().message;
    EXPECT_EQ(config->uri, "local:");
    EXPECT_EQ(config->rateHz, 50);
    EXPECT_EQ(config->bus, "system");
    EXPECT_EQ(config->logLevel, "info");
    EXPECT_EQ(config->maxClients, 64u);
    EXPECT_EQ(config->historyLimit, 10u);
    EXPECT_FALSE(config->gravity.given());
    EXPECT_FALSE(config->applyMountMatrix);
    EXPECT_FALSE(config->hardwareOffsets) << "opt-in: every reader of the device sees it";
    EXPECT_TRUE(config->socketPath.empty());
    EXPECT_TRUE(config->calibrationPath.empty());
    EXPECT_EQ(config->driftBoundMg, 1.0);
    EXPECT_FALSE(config->refineOffset);
    EXPECT_TRUE(config->metricsDirectory.empty()) << "metrics are opt-in";
}

TEST(DaemonConfig, EverySettingIsRead) {
    const char* text = "# comment\n"
                       "[accelcald]\n"
                       "uri = ip:192.168.1.20\n"
                       "device = mpu6500\n"
                       "rate = 200.5\n"
                       "socket = /run/test/readings.sock\n"
                       "calibration = /var/lib/accelcal/calibration.conf\n"
                       "bus = unix:path=/tmp/bus\n"
                       "log-level = debug\n"
                       "gravity = 9.7915\n"
                       "latitude = 52.52\n"
                       "altitude = 34\n"
                       "max-clients = 8\n"
                       "apply-mount-matrix = yes\n"
                       "queue-limit = 65536\n"
                       "stall-timeout = 2.5\n"
                       "drift-bound = 2.5\n"
                       "refine-offset = on\n"
                       "hardware-offsets = on\n"
                       "latency = 2\n"
                       "idle-timeout = 0.5\n"
                       "history = 25\n"
                       "gyroscope = false\n"
                       "refine-gyro-bias = off\n";
    auto config = parseDaemonConfig(text, "accelcald.conf");
    ASSERT_TRUE(config) << config.error().message;
    EXPECT_EQ(config->uri, "ip:192.168.1.20");
    EXPECT_EQ(config->device, "mpu6500");
    EXPECT_EQ(config->rateHz, 200.5);
    EXPECT_EQ(config->socketPath, "/run/test/readings.sock");
    EXPECT_EQ(config->calibrationPath, "/var/lib/accelcal/calibration.conf");
    EXPECT_EQ(config->bus, "unix:path=/tmp/bus");
    EXPECT_EQ(config->logLevel, "debug");
    EXPECT_EQ(config->gravity.value, 9.7915);
    EXPECT_EQ(config->gravity.latitudeDeg, 52.52);
    EXPECT_EQ(config->gravity.altitudeM, 34);
    EXPECT_EQ(config->maxClients, 8u);
    EXPECT_TRUE(config->applyMountMatrix);
    EXPECT_EQ(config->queueLimitBytes, 65536u);
    EXPECT_EQ(config->driftBoundMg, 2.5);
    EXPECT_TRUE(config->refineOffset);
    EXPECT_EQ(config->stallTimeoutUs, 2'500'000u);
    EXPECT_TRUE(config->hardwareOffsets);
    EXPECT_EQ(config->latencyMs, 2);
    EXPECT_EQ(DaemonConfig{}.latencyMs, 40);
    EXPECT_EQ(config->idleTimeoutUs, 500'000u);
    EXPECT_EQ(DaemonConfig{}.idleTimeoutUs, 30'000'000u);
    EXPECT_EQ(config->historyLimit, 25u);
    EXPECT_FALSE(config->gyroscope);
    EXPECT_TRUE(DaemonConfig{}.gyroscope);
    EXPECT_FALSE(config->refineGyroBias);
    EXPECT_TRUE(DaemonConfig{}.refineGyroBias);
}

// Issue 13: "gravity = 9.5" loaded, and then every Wizard.Start failed.
TEST(DaemonConfig, GravityHasTheFitsRange) {
    DaemonConfig config;
    EXPECT_TRUE(applyDaemonSetting(config, "gravity", "9.7915"));
    for (const char* bad : {"9.5", "10.4", "9.0"}) {
        const auto result = applyDaemonSetting(config, "gravity", bad);
        ASSERT_FALSE(result) << bad;
        EXPECT_NE(result.error().message.find("[9.7, 9.9]"), std::string::npos)
            << result.error().message;
    }
}

TEST(DaemonConfig, EveryNameIsASetting) {
    // The list docs and conf/accelcald.conf are written from: each name must
    // be accepted by applyDaemonSetting (a bad value, not an unknown key).
    for (std::string_view name : daemonSettingNames()) {
        DaemonConfig config;
        auto result = applyDaemonSetting(config, name, "\x01");
        ASSERT_FALSE(result) << name;
        EXPECT_EQ(result.error().message.find("unknown setting"), std::string::npos) << name;
    }
    DaemonConfig config;
    auto unknown = applyDaemonSetting(config, "colour", "blue");
    ASSERT_FALSE(unknown);
    EXPECT_EQ(unknown.error().message, "unknown setting 'colour'");
}

// "#key = value" lines of conf/accelcald.conf are settings, "# text" lines
// prose.
bool isCommentedSetting(std::string_view line) {
    if (line.size() < 2 || line[0] != '#')
        return false;
    size_t end = 1;
    while (end < line.size() && ((line[end] >= 'a' && line[end] <= 'z') || line[end] == '-'))
        ++end;
    return end > 1 && line.substr(end, 2) == " =";
}

TEST(DaemonConfig, ShippedDefaultFileParses) {
    // conf/accelcald.conf lists every setting commented out: it must read
    // as the defaults, and uncommenting every line must still parse.
    std::ifstream in(ACCELCAL_SOURCE_ROOT "/conf/accelcald.conf");
    ASSERT_TRUE(in) << "conf/accelcald.conf is missing";
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto config = parseDaemonConfig(text, "accelcald.conf");
    ASSERT_TRUE(config) << config.error().message;
    EXPECT_EQ(config->rateHz, DaemonConfig{}.rateHz);

    std::string uncommented;
    size_t settings = 0;
    for (size_t pos = 0; pos < text.size();) {
        size_t end = text.find('\n', pos);
        std::string line = text.substr(pos, end - pos);
        pos = end == std::string::npos ? text.size() : end + 1;
        if (isCommentedSetting(line)) {
            line.erase(0, 1);
            ++settings;
        }
        uncommented += line + "\n";
    }
    EXPECT_EQ(settings, daemonSettingNames().size()) << uncommented;
    auto all = parseDaemonConfig(uncommented, "accelcald.conf");
    ASSERT_TRUE(all) << all.error().message << "\n" << uncommented;
}

struct BadConfig {
    std::string text;
    std::string message;
};

TEST(DaemonConfig, ProblemsAreReportedWithLineAndName) {
    const BadConfig cases[] = {
        {"[accelcald]\nrate = fast\n", "test.conf: line 2: rate: 'fast' is not a sampling rate"},
        {"[accelcald]\nmetrics-dir = var/lib/x\n", "metrics-dir: 'var/lib/x' is not an absolute"},
        {"[accelcald]\nmetrics-dir = /var/lib/x/\n", "metrics-dir: '/var/lib/x/' is not"},
        {"[accelcald]\nrate = 0\n", "rate: '0' is not a sampling rate in Hz in (0, 1000]"},
        {"[accelcald]\nrate = 50,0\n", "rate: '50,0' is not"},
        {"[accelcald]\nrate = nan\n", "rate: 'nan' is not"},
        {"[accelcald]\nmax-clients = 0\n", "max-clients: '0' is not a client count"},
        {"[accelcald]\nmax-clients = 2.5\n", "max-clients: '2.5' is not"},
        {"[accelcald]\ngravity = 1\n", "gravity: '1' is not a local gravity"},
        {"[accelcald]\nlatitude = 91\n", "latitude: '91' is not"},
        {"[accelcald]\naltitude = high\n", "altitude: 'high' is not"},
        {"[accelcald]\nlog-level = chatty\n", "log-level: 'chatty' is not a log level"},
        {"[accelcald]\nbus = mybus\n", "bus: 'mybus' is not system, session or a D-Bus address"},
        {"[accelcald]\nuri = localhost\n", "uri: 'localhost' is not a libiio URI"},
        {"[accelcald]\nsocket = readings.sock\n", "socket: 'readings.sock' is not an absolute"},
        {"[accelcald]\nsocket = /" + std::string(120, 's') + "\n", "a path of at most 107 bytes"},
        {"[accelcald]\ncalibration = etc/calibration.conf\n",
         "calibration: 'etc/calibration.conf'"},
        {"[accelcald]\napply-mount-matrix = maybe\n", "apply-mount-matrix: 'maybe' is not true"},
        {"[accelcald]\nstall-timeout = -1\n", "stall-timeout: '-1' is not"},
        {"[accelcald]\nhardware-offsets = 2\n", "hardware-offsets: '2' is not true or false"},
        {"[accelcald]\ngyroscope = maybe\n", "gyroscope: 'maybe' is not true or false"},
        {"[accelcald]\nrefine-gyro-bias = 2\n", "refine-gyro-bias: '2' is not true or false"},
        {"[accelcald]\nqueue-limit = 10\n", "queue-limit: '10' is not"},
        {"[accelcald]\ndrift-bound = 0.05\n", "drift-bound: '0.05' is not an RMS"},
        {"[accelcald]\ndrift-bound = 31\n", "drift-bound: '31' is not"},
        {"[accelcald]\nrefine-offset = maybe\n", "refine-offset: 'maybe' is not true"},
        {"[accelcald]\nlatency = 0\n", "latency: '0' is not a latency in ms in (0, 1000]"},
        {"[accelcald]\nlatency = 1001\n", "latency: '1001' is not"},
        {"[accelcald]\nidle-timeout = -1\n", "idle-timeout: '-1' is not a time in seconds"},
        {"[accelcald]\nhistory = 0\n", "history: '0' is not a number of calibrations in [1, 100]"},
        {"[accelcald]\nhistory = 101\n", "history: '101' is not"},
        {"[accelcald]\nfrobnicate = 1\n", "test.conf: line 2: unknown setting 'frobnicate'"},
        {"[daemon]\nrate = 5\n", "test.conf: line 2: unknown section [daemon] (only [accelcald])"},
        {"rate = 5\n", "test.conf: line 1: 'rate' outside the [accelcald] section"},
        {"[accelcald]\nrate = 5\nrate = 6\n", "test.conf: line 3: rate given twice"},
        {"[accelcald\nrate = 5\n", "test.conf: line 1: expected"},
        {"[accelcald]\njust words\n", "test.conf: line 2: expected 'key = value'"},
    };
    for (const BadConfig& c : cases) {
        auto config = parseDaemonConfig(c.text, "test.conf");
        ASSERT_FALSE(config) << c.text;
        EXPECT_LT(config.error().code, 0);
        EXPECT_NE(config.error().message.find(c.message), std::string::npos)
            << "'" << config.error().message << "' lacks '" << c.message << "'";
    }
}

TEST(DaemonConfig, AllProblemsAreReportedAtOnce) {
    auto config = parseDaemonConfig("[accelcald]\nrate = x\nbus = y\n[other]\nz = 1\n", "f");
    ASSERT_FALSE(config);
    EXPECT_EQ(config.error().message,
              "f: line 2: rate: 'x' is not a sampling rate in Hz in (0, 1000]\n"
              "f: line 3: bus: 'y' is not system, session or a D-Bus address "
              "like unix:path=/run/x\n"
              "f: line 5: unknown section [other] (only [accelcald])");
}

TEST(DaemonConfig, LoadFromFile) {
    test::TempDir dir;
    auto missing = loadDaemonConfig(dir.file("accelcald.conf"));
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, -ENOENT);

    std::string path = dir.file("accelcald.conf");
    std::ofstream(path) << "[accelcald]\n    rate = 100   ; indented, inline comment\n";
    auto config = loadDaemonConfig(path);
    ASSERT_TRUE(config) << config.error().message;
    EXPECT_EQ(config->rateHz, 100);

    std::ofstream(path) << "[accelcald]\nrate = -3\n";
    auto bad = loadDaemonConfig(path);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find(path + ": line 2: rate: '-3'"), std::string::npos)
        << bad.error().message;
}

} // namespace
} // namespace accel
