// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stream/client_session.h"

namespace accel::stream {
namespace {

const StreamInfo kInfo{"mpu6050", 1000, true, "cal-1"};

std::vector<Reading> readings(uint64_t first, size_t count) {
    std::vector<Reading> out(count);
    for (size_t i = 0; i < count; ++i) {
        out[i].seq = first + i;
        out[i].timestampNs = int64_t(first + i) * 1'000'000;
        out[i].corrected = {0.1, 0.2, 9.8};
    }
    return out;
}

// Takes everything queued, as the socket would, and parses it as JSON lines.
std::vector<nlohmann::json> drain(ClientSession& session) {
    std::vector<nlohmann::json> out;
    std::string text(session.pending());
    session.consume(text.size());
    size_t start = 0;
    for (size_t nl; (nl = text.find('\n', start)) != std::string::npos; start = nl + 1)
        out.push_back(nlohmann::json::parse(text.substr(start, nl - start)));
    EXPECT_EQ(start, text.size()) << "output must end with a complete line";
    return out;
}

// What the session is sent as the stream's info goes through `infos`, one
// change after another.
std::vector<nlohmann::json> announced(ClientSession& session,
                                      const std::vector<StreamInfo>& infos) {
    for (size_t i = 1; i < infos.size(); ++i)
        session.infoChanged(infos[i - 1], infos[i]);
    return drain(session);
}

void offer(ClientSession& session, const std::vector<Reading>& batch) {
    EncodedBatch encoded;
    encoded.reset(batch);
    session.offer(encoded);
}

TEST(ClientSession, GreetsWithHelloThenStreamsEveryReading) {
    ClientSession session({}, kInfo);
    offer(session, readings(1, 3));
    const auto lines = drain(session);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0]["class"], "HELLO");
    for (int i = 1; i <= 3; ++i) {
        EXPECT_EQ(lines[i]["class"], "ACCEL");
        EXPECT_EQ(lines[i]["seq"], i);
    }
}

TEST(ClientSession, GrantsLatencyInWholeSamplesBoundedByTheDefault) {
    ClientSession session({}, kInfo);
    auto lines = drain(session);
    EXPECT_EQ(lines[0]["latency_ms"], 40); // the default, 40 samples at 1 kHz
    EXPECT_EQ(session.latencySamples(), 40u);

    session.receive("{\"cmd\":\"watch\",\"latency_ms\":2.7}\n", kInfo);
    lines = drain(session);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0]["class"], "WATCH");
    EXPECT_EQ(lines[0]["latency_ms"], 2); // rounded down to whole periods
    EXPECT_EQ(session.latencySamples(), 2u);

    // Other watch members keep it; a request beyond the default gets the
    // default, less than a period gets one period, 0 withdraws it.
    session.receive("{\"cmd\":\"watch\",\"raw\":true}\n", kInfo);
    EXPECT_EQ(drain(session)[0]["latency_ms"], 2);
    session.receive("{\"cmd\":\"watch\",\"latency_ms\":5000}\n", kInfo);
    EXPECT_EQ(drain(session)[0]["latency_ms"], 40);
    session.receive("{\"cmd\":\"watch\",\"latency_ms\":0.2}\n", kInfo);
    EXPECT_EQ(drain(session)[0]["latency_ms"], 1);
    session.receive("{\"cmd\":\"watch\",\"latency_ms\":0}\n", kInfo);
    EXPECT_EQ(drain(session)[0]["latency_ms"], 40);

    // A bad value is refused and changes nothing.
    session.receive("{\"cmd\":\"watch\",\"latency_ms\":-1}\n", kInfo);
    lines = drain(session);
    EXPECT_EQ(lines[0]["class"], "ERROR");
    EXPECT_EQ(lines[0]["code"], "bad-argument");
    EXPECT_EQ(session.latencySamples(), 40u);

    // At a new rate the grant is recomputed in that rate's periods.
    session.receive("{\"cmd\":\"watch\",\"latency_ms\":10}\n", kInfo);
    drain(session);
    StreamInfo slower = kInfo;
    slower.rateHz = 333;
    session.infoChanged(kInfo, slower);
    EXPECT_EQ(session.latencySamples(), 3u);
    EXPECT_NEAR(session.view().latencyMs, 9.009, 1e-3);
}

TEST(ClientSession, DecimatesToTheRequestedRate) {
    ClientSession session({}, kInfo);
    session.receive("{\"cmd\":\"watch\",\"rate_hz\":100}\n", kInfo);
    auto lines = drain(session);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[1]["class"], "WATCH");
    EXPECT_EQ(lines[1]["decimation"], 10);
    EXPECT_EQ(lines[1]["rate_hz"], 100);
    for (uint64_t seq = 1; seq <= 100; seq += 7) // batches of odd sizes
        offer(session, readings(seq, 7));
    lines = drain(session);
    ASSERT_EQ(lines.size(), 11u); // seq 1, 11, ..., 101 of 1..105
    for (size_t i = 0; i < lines.size(); ++i)
        EXPECT_EQ(lines[i]["seq"], 1 + 10 * i);
}

TEST(ClientSession, RawModeAddsUncorrectedValues) {
    ClientSession session({}, kInfo);
    session.receive("{\"cmd\":\"watch\",\"raw\":true}\n", kInfo);
    offer(session, readings(1, 1));
    const auto lines = drain(session);
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_TRUE(lines[2].contains("raw_x"));
    EXPECT_TRUE(lines[2].contains("counts"));
}

// "gyro_raw" brings the gyro's own fields with it, and says so ("gyro":
// true); turned off again, the client's own "gyro" setting applies.
TEST(ClientSession, GyroRawBringsTheGyroAndLeavesItsSettingAlone) {
    std::vector<Reading> batch = readings(1, 20);
    for (Reading& r : batch) {
        r.gyro = std::array<double, 3>{0.001, -0.002, 0.5};
        r.gyroRaw = {0.011, 0.008, 0.51};
        r.gyroCounts = {10, 8, 479};
    }
    ClientSession session({}, kInfo);
    session.receive("{\"cmd\":\"watch\",\"gyro_raw\":true,\"rate_hz\":200}\n", kInfo);
    offer(session, batch);
    auto lines = drain(session);
    ASSERT_EQ(lines.size(), 2u + 4u); // HELLO, WATCH, every 5th of 20
    EXPECT_EQ(lines[0]["gyro_raw"], false);
    EXPECT_EQ(lines[1]["gyro_raw"], true);
    EXPECT_EQ(lines[1]["gyro"], true);
    EXPECT_EQ(lines[1]["decimation"], 5);
    for (size_t i = 2; i < lines.size(); ++i) {
        EXPECT_EQ(lines[i]["seq"], 1 + 5 * (i - 2));
        EXPECT_EQ(lines[i]["gz"], 0.5);
        EXPECT_EQ(lines[i]["graw_x"], 0.011);
        EXPECT_EQ(lines[i]["gcounts"], nlohmann::json::array({10, 8, 479}));
    }
    session.receive("{\"cmd\":\"hello\"}\n", kInfo);
    EXPECT_EQ(drain(session).at(0)["gyro_raw"], true);

    session.receive("{\"cmd\":\"watch\",\"gyro_raw\":false}\n", kInfo);
    offer(session, batch);
    lines = drain(session);
    ASSERT_EQ(lines.size(), 5u);
    EXPECT_EQ(lines[0]["gyro"], false);
    EXPECT_FALSE(lines[1].contains("gx") || lines[1].contains("graw_x"));

    session.receive("{\"cmd\":\"watch\",\"gyro\":true,\"gyro_raw\":true}\n", kInfo);
    session.receive("{\"cmd\":\"watch\",\"gyro_raw\":false}\n", kInfo);
    offer(session, batch);
    lines = drain(session);
    ASSERT_EQ(lines.size(), 6u);
    EXPECT_EQ(lines[1]["gyro"], true);
    EXPECT_TRUE(lines[2].contains("gx"));
    EXPECT_FALSE(lines[2].contains("graw_x") || lines[2].contains("gcounts"));

    // A wrong type: an ERROR, and the settings stay.
    session.receive("{\"cmd\":\"watch\",\"gyro_raw\":\"yes\"}\n", kInfo);
    lines = drain(session);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0]["class"], "ERROR");
    EXPECT_EQ(lines[0]["code"], "bad-argument");
    EXPECT_EQ(session.view().gyroRaw, false);
    EXPECT_EQ(session.view().gyro, true);
}

TEST(ClientSession, DropsWhatDoesNotFitAndReportsTheCount) {
    ClientSession session({.queueLimitBytes = 1000, .maxLineBytes = 4096}, kInfo);
    offer(session, readings(1, 100)); // ~70 bytes each: most cannot fit
    EXPECT_LE(session.pendingBytes(), 1000u);
    const uint64_t dropped = session.droppedTotal();
    EXPECT_GT(dropped, 80u);
    auto lines = drain(session);
    const size_t delivered = lines.size() - 1;
    EXPECT_EQ(delivered + dropped, 100u);

    offer(session, readings(101, 1));
    lines = drain(session);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0]["class"], "DROPPED");
    EXPECT_EQ(lines[0]["count"], dropped);
    EXPECT_EQ(lines[1]["seq"], 101);
}

TEST(ClientSession, ErrorsForBadCommandsAndCarriesOn) {
    ClientSession session({.queueLimitBytes = 4096, .maxLineBytes = 64}, kInfo);
    drain(session);
    session.receive("garbage\n{\"cmd\":\"nope\"}\n", kInfo);
    session.receive(std::string(1000, 'x'), kInfo);
    session.receive("\n{\"cmd\":\"ping\",\"id\":3}\r\n\n", kInfo);
    const auto lines = drain(session);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0]["code"], "bad-json");
    EXPECT_EQ(lines[1]["code"], "unknown-command");
    EXPECT_EQ(lines[2]["code"], "line-too-long");
    EXPECT_EQ(lines[3]["class"], "PONG");
    EXPECT_EQ(lines[3]["id"], 3);
    EXPECT_FALSE(session.overflowed());
}

TEST(ClientSession, AClientThatNeverReadsItsRepliesOverflows) {
    ClientSession session({.queueLimitBytes = 1024, .maxLineBytes = 4096}, kInfo);
    std::string pings;
    for (int i = 0; i < 100; ++i)
        pings += "{\"cmd\":\"hello\"}\n";
    for (int i = 0; i < 1000 && !session.overflowed(); ++i)
        session.receive(pings, kInfo);
    EXPECT_TRUE(session.overflowed());
    EXPECT_LE(session.pendingBytes(), 1024 + ClientSession::kControlReserve);
}

TEST(ClientSession, AnnouncesCalibrationAndRateChanges) {
    ClientSession session({}, kInfo);
    session.receive("{\"cmd\":\"watch\",\"rate_hz\":100}\n", kInfo);
    drain(session);
    StreamInfo recalibrated = kInfo;
    recalibrated.calibrationId = "cal-2";
    StreamInfo slower = recalibrated;
    slower.rateHz = 200;
    const auto lines = announced(session, {kInfo, recalibrated, slower});
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0]["class"], "CALIBRATION");
    EXPECT_EQ(lines[0]["calibration_id"], "cal-2");
    EXPECT_EQ(lines[1]["class"], "DEVICE");
    EXPECT_EQ(lines[1]["rate_hz"], 200);
    EXPECT_EQ(session.view().decimation, 2u);
}

TEST(ClientSession, AnnouncesTheSensorGoingAwayAndComingBack) {
    StreamInfo streaming = kInfo;
    streaming.state = "streaming";
    ClientSession session({}, streaming);
    EXPECT_EQ(drain(session)[0]["state"], "streaming");
    StreamInfo gone = streaming;
    gone.state = "no-device";
    const auto lines = announced(session, {streaming, gone, streaming});
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0]["class"], "DEVICE");
    EXPECT_EQ(lines[0]["state"], "no-device");
    EXPECT_EQ(lines[1]["state"], "streaming");
}

TEST(ClientSession, SwitchesToBinaryAfterTheWatchReply) {
    ClientSession session({}, kInfo);
    drain(session);
    session.receive("{\"cmd\":\"watch\",\"format\":\"binary\"}\n{\"cmd\":\"ping\"}\n", kInfo);
    offer(session, readings(5, 2));
    std::string bytes(session.pending());
    const size_t nl = bytes.find('\n');
    ASSERT_NE(nl, std::string::npos);
    const auto watch = nlohmann::json::parse(bytes.substr(0, nl));
    EXPECT_EQ(watch["class"], "WATCH");
    EXPECT_EQ(watch["format"], "binary");
    std::string_view rest = std::string_view(bytes).substr(nl + 1);
    // A PONG text record, then two ACCEL records.
    ASSERT_GE(rest.size(), 8u);
    EXPECT_EQ(rest[3], char(binary::RecordType::Text));
    const size_t textLength = uint8_t(rest[4]) | uint8_t(rest[5]) << 8;
    EXPECT_EQ(rest.substr(8, textLength - 8), R"({"class":"PONG"})");
    rest.remove_prefix(textLength);
    ASSERT_EQ(rest.size(), 2 * binary::kAccelSize);
    EXPECT_EQ(rest[3], char(binary::RecordType::Accel));
    EXPECT_EQ(uint8_t(rest[8]), 5);
    EXPECT_EQ(uint8_t(rest[binary::kAccelSize + 8]), 6);
}

TEST(ClientSession, DisabledWatchSendsNoReadings) {
    ClientSession session({}, kInfo);
    session.receive("{\"cmd\":\"watch\",\"enable\":false}\n", kInfo);
    drain(session);
    offer(session, readings(1, 10));
    EXPECT_EQ(session.pendingBytes(), 0u);
}

TEST(EncodedBatch, EncodesEachReadingOncePerFormatWhateverTheClientCount) {
    std::vector<ClientSession> sessions;
    for (int i = 0; i < 10; ++i)
        sessions.emplace_back(SessionLimits{}, kInfo);
    sessions[0].receive("{\"cmd\":\"watch\",\"format\":\"binary\"}\n", kInfo);
    const auto batch = readings(1, 5);
    EncodedBatch encoded;
    encoded.reset(batch);
    for (auto& session : sessions)
        session.offer(encoded);
    EXPECT_EQ(encoded.recordsEncoded(), 10u); // 5 as JSON, 5 as binary
}

} // namespace
} // namespace accel::stream
