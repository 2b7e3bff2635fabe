// SPDX-License-Identifier: LGPL-2.1-or-later
#include <climits>
#include <clocale>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <random>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/number_format.h"
#include "stream/protocol.h"

namespace accel::stream {
namespace {

Reading sampleReading() {
    Reading r;
    r.seq = 42;
    r.timestampNs = 1700000000123456789;
    r.corrected = {0.0123456789, -9.80665, 0.5};
    r.raw = {0.01196, -9.81032, 0.598};
    r.counts = {20, -16405, 1000};
    return r;
}

TEST(Protocol, AccelJsonIsOneCompactLine) {
    std::string out;
    appendAccelJson(out, sampleReading(), false);
    EXPECT_EQ(out, R"({"class":"ACCEL","seq":42,"t_ns":1700000000123456789,)"
                   R"("x":0.012346,"y":-9.80665,"z":0.5})"
                   "\n");
}

// The values' text is written by hand where that is faster: it must be
// exactly what the shortest round-trip form of the rounded value is.
TEST(Protocol, AccelJsonValuesAreTheShortestTextOfTheRoundedValue) {
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> exponent(-8, 5);
    std::vector<double> values{0.001,     0.0009995, 0.000999, 0.0010004, 9999.999999, 9999.9999996,
                               10000,     0.1,       1,        123.4565,  -0.00123,    -1e-7,
                               0.0000005, 5e-7,      -5e-7,    1000,      100,         0.5};
    for (int i = 0; i < 200000; ++i)
        values.push_back((rng() & 1 ? -1 : 1) * std::pow(10.0, exponent(rng)));
    for (double v : values) {
        Reading r;
        r.corrected = {v, -v, v / 3};
        std::string out;
        appendAccelJson(out, r, false);
        std::string want = R"({"class":"ACCEL","seq":0,"t_ns":0)";
        for (const char* key : {R"(,"x":)", R"(,"y":)", R"(,"z":)"}) {
            const double x = key[2] == 'x' ? v : key[2] == 'y' ? -v : v / 3;
            const double rounded = std::round(x * 1e6) / 1e6;
            want += key;
            want += formatDouble(rounded == 0 ? 0.0 : rounded);
        }
        want += "}\n";
        ASSERT_EQ(out, want) << v;
    }
}

TEST(Protocol, AccelJsonRoundsHalfWayValuesAsStdRound) {
    // The encoder rounds without std::round: the halves and their
    // neighbours, where a rounding by hand goes wrong if anywhere.
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int64_t> micro(-9'999'999'999, 9'999'999'999);
    for (int i = 0; i < 100000; ++i) {
        const double half = (double(micro(rng)) + 0.5) / 1e6;
        for (double v : {half, std::nextafter(half, 0.0), std::nextafter(half, 1e300)}) {
            Reading r;
            r.corrected = {v, -v, 0};
            std::string out;
            appendAccelJson(out, r, false);
            std::string want = R"({"class":"ACCEL","seq":0,"t_ns":0)";
            for (double x : {v, -v}) {
                const double rounded = std::round(x * 1e6) / 1e6;
                want += x == v ? R"(,"x":)" : R"(,"y":)";
                want += formatDouble(rounded == 0 ? 0.0 : rounded);
            }
            want += R"(,"z":0})"
                    "\n";
            ASSERT_EQ(out, want) << std::setprecision(17) << v;
        }
    }
}

TEST(Protocol, AccelJsonIntegersAtEveryLength) {
    std::vector<int64_t> times{0, 1, -1, 9, 10, 99, 100, INT64_MAX, INT64_MIN};
    for (int64_t p = 10; p > 0 && p < INT64_MAX / 10; p *= 10)
        for (int64_t t : {p - 1, p, p + 1, -p})
            times.push_back(t);
    for (int64_t t : times) {
        Reading r;
        r.seq = uint64_t(t);
        r.timestampNs = t;
        r.counts = {INT16_MIN, int16_t(t % 1000), INT16_MAX};
        std::string out;
        appendAccelJson(out, r, true);
        const auto json = nlohmann::json::parse(out);
        EXPECT_EQ(json["seq"].get<uint64_t>(), uint64_t(t)) << out;
        EXPECT_EQ(json["t_ns"].get<int64_t>(), t) << out;
        EXPECT_EQ(json["counts"], nlohmann::json::array({INT16_MIN, int16_t(t % 1000), INT16_MAX}));
        EXPECT_NE(out.find(R"("t_ns":)" + std::to_string(t) + ","), std::string::npos) << out;
    }
}

TEST(Protocol, AccelJsonTheLongestLineIsWholeAndAppended) {
    // Every field at its longest text, appended after what the batch holds
    // (the line is written in place: ASan checks that nothing lands outside).
    Reading r;
    r.seq = UINT64_MAX;
    r.timestampNs = INT64_MIN;
    r.corrected = {-1.2345678901234567e300, -2.2250738585072014e300, -1.7976931348623157e300};
    r.raw = r.corrected;
    r.counts = {INT16_MIN, INT16_MIN, INT16_MIN};
    r.temperatureC = -1.2345678901234567e300;
    r.gyro = r.corrected;
    r.gyroRaw = r.corrected;
    r.gyroCounts = r.counts;
    std::string out = "before\n";
    appendAccelJson(out, r, true, true, true, true);
    appendAccelJson(out, r, true, true, true, true);
    ASSERT_EQ(out.substr(0, 7), "before\n");
    const std::string line = out.substr(7, (out.size() - 7) / 2);
    EXPECT_EQ(out.substr(7 + line.size()), line);
    const auto json = nlohmann::json::parse(line);
    EXPECT_EQ(json["seq"].get<uint64_t>(), UINT64_MAX);
    EXPECT_EQ(json["t_ns"].get<int64_t>(), INT64_MIN);
    EXPECT_EQ(json["x"].get<double>(), std::round(r.corrected[0] * 1e6) / 1e6);
    EXPECT_EQ(json["temp_c"].get<double>(), std::round(r.temperatureC * 1e3) / 1e3);
    EXPECT_EQ(json["graw_z"].get<double>(), std::round(r.corrected[2] * 1e6) / 1e6);
    EXPECT_EQ(json["gcounts"], nlohmann::json::array({INT16_MIN, INT16_MIN, INT16_MIN}));
    EXPECT_EQ(line.back(), '\n');
}

TEST(Protocol, AccelJsonRawAddsUncorrectedValuesAndCounts) {
    std::string out;
    appendAccelJson(out, sampleReading(), true);
    const auto json = nlohmann::json::parse(out);
    EXPECT_EQ(json["raw_x"], 0.01196);
    EXPECT_EQ(json["raw_y"], -9.81032);
    EXPECT_EQ(json["raw_z"], 0.598);
    EXPECT_EQ(json["counts"], nlohmann::json::array({20, -16405, 1000}));
    EXPECT_EQ(json["x"], 0.012346);
}

TEST(Protocol, AccelJsonIgnoresACommaDecimalLocale) {
    const std::string saved = std::setlocale(LC_ALL, nullptr);
    ASSERT_NE(std::setlocale(LC_ALL, "de_DE.UTF-8"), nullptr) << "locales-all is needed";
    std::string out;
    appendAccelJson(out, sampleReading(), true);
    const std::string hello = helloJson({"mpu6050", 12.5, true, "abc"}, {});
    std::setlocale(LC_ALL, saved.c_str());
    EXPECT_NE(out.find(R"("y":-9.80665)"), std::string::npos) << out;
    EXPECT_NE(hello.find(R"("rate_hz":12.5)"), std::string::npos) << hello;
}

TEST(Protocol, NegativeZeroAndNonFiniteStayValidJson) {
    Reading r;
    r.corrected = {-1e-9, std::nan(""), 1.0};
    std::string out;
    appendAccelJson(out, r, false);
    EXPECT_NE(out.find(R"("x":0,"y":null,"z":1)"), std::string::npos) << out;
    EXPECT_FALSE(nlohmann::json::parse(out, nullptr, false).is_discarded());
}

uint16_t u16(const std::string& s, size_t at) {
    return uint16_t(uint8_t(s[at]) | uint8_t(s[at + 1]) << 8);
}
uint64_t u64(const std::string& s, size_t at) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i)
        v = v << 8 | uint8_t(s[at + i]);
    return v;
}
float f32(const std::string& s, size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i)
        v = v << 8 | uint8_t(s[at + i]);
    float f;
    std::memcpy(&f, &v, 4);
    return f;
}

TEST(Protocol, BinaryAccelRecordLayout) {
    std::string out;
    appendAccelBinary(out, sampleReading(), false);
    ASSERT_EQ(out.size(), binary::kAccelSize);
    EXPECT_EQ(out.substr(0, 2), "AC");
    EXPECT_EQ(out[2], 1);
    EXPECT_EQ(out[3], 1);
    EXPECT_EQ(u16(out, 4), binary::kAccelSize);
    EXPECT_EQ(u16(out, 6), 0);
    EXPECT_EQ(u64(out, 8), 42u);
    EXPECT_EQ(int64_t(u64(out, 16)), 1700000000123456789);
    EXPECT_EQ(f32(out, 24), 0.0123456789f);
    EXPECT_EQ(f32(out, 28), -9.80665f);
    EXPECT_EQ(f32(out, 32), 0.5f);
}

TEST(Protocol, BinaryAccelRawRecordLayout) {
    std::string out;
    appendAccelBinary(out, sampleReading(), true);
    ASSERT_EQ(out.size(), binary::kAccelRawSize);
    EXPECT_EQ(out[3], 2);
    EXPECT_EQ(u16(out, 4), binary::kAccelRawSize);
    EXPECT_EQ(f32(out, 36), 0.01196f);
    EXPECT_EQ(f32(out, 40), -9.81032f);
    EXPECT_EQ(f32(out, 44), 0.598f);
    EXPECT_EQ(int16_t(u16(out, 48)), 20);
    EXPECT_EQ(int16_t(u16(out, 50)), -16405);
    EXPECT_EQ(int16_t(u16(out, 52)), 1000);
    EXPECT_EQ(u16(out, 54), 0);
}

// The encoder writes every field where include/accelcal/wire.h, which the
// client library decodes by, says it is.
TEST(Protocol, BinaryRecordsMatchTheWireHeader) {
    Reading reading = sampleReading();
    reading.temperatureC = 31.25;
    struct Case {
        bool raw, temp;
        unsigned type;
        size_t size;
    };
    for (const Case& c :
         {Case{false, false, ACCELCAL_WIRE_ACCEL, ACCELCAL_WIRE_ACCEL_SIZE},
          Case{true, false, ACCELCAL_WIRE_ACCEL_RAW, ACCELCAL_WIRE_ACCEL_RAW_SIZE},
          Case{false, true, ACCELCAL_WIRE_ACCEL_TEMP, ACCELCAL_WIRE_ACCEL_TEMP_SIZE},
          Case{true, true, ACCELCAL_WIRE_ACCEL_RAW_TEMP, ACCELCAL_WIRE_ACCEL_RAW_TEMP_SIZE}}) {
        SCOPED_TRACE(c.type);
        std::string out;
        appendAccelBinary(out, reading, c.raw, c.temp);
        ASSERT_EQ(out.size(), c.size);
        EXPECT_EQ(out[ACCELCAL_WIRE_OFFSET_MAGIC], ACCELCAL_WIRE_MAGIC0);
        EXPECT_EQ(out[ACCELCAL_WIRE_OFFSET_MAGIC + 1], ACCELCAL_WIRE_MAGIC1);
        EXPECT_EQ(out[ACCELCAL_WIRE_OFFSET_VERSION], ACCELCAL_WIRE_BINARY_VERSION);
        EXPECT_EQ(uint8_t(out[ACCELCAL_WIRE_OFFSET_TYPE]), c.type);
        EXPECT_EQ(u16(out, ACCELCAL_WIRE_OFFSET_LENGTH), c.size);
        EXPECT_EQ(u64(out, ACCELCAL_WIRE_OFFSET_SEQ), 42u);
        EXPECT_EQ(int64_t(u64(out, ACCELCAL_WIRE_OFFSET_T_NS)), 1700000000123456789);
        EXPECT_EQ(f32(out, ACCELCAL_WIRE_OFFSET_XYZ + 8), 0.5f);
        if (c.raw) {
            EXPECT_EQ(f32(out, ACCELCAL_WIRE_OFFSET_RAW_XYZ + 4), -9.81032f);
            EXPECT_EQ(int16_t(u16(out, ACCELCAL_WIRE_OFFSET_COUNTS + 2)), -16405);
        }
        if (c.temp) {
            EXPECT_EQ(f32(out, c.raw ? ACCELCAL_WIRE_OFFSET_RAW_TEMP : ACCELCAL_WIRE_OFFSET_TEMP),
                      31.25f);
        }
    }
}

TEST(Protocol, ControlMessagesAreFramedPerFormat) {
    std::string line, record;
    appendControl(line, WireFormat::Json, droppedJson(7));
    appendControl(record, WireFormat::Binary, droppedJson(7));
    EXPECT_EQ(line, "{\"class\":\"DROPPED\",\"count\":7}\n");
    EXPECT_EQ(record.substr(0, 4), std::string("AC\x01\x03", 4));
    EXPECT_EQ(u16(record, 4), record.size());
    EXPECT_EQ(record.substr(8), "{\"class\":\"DROPPED\",\"count\":7}");
}

TEST(Protocol, HelloAnnouncesEverythingAClientNeeds) {
    const auto hello = nlohmann::json::parse(helloJson({"mpu6050", 50, true, "2026-01-01"}, {}));
    EXPECT_EQ(hello["class"], "HELLO");
    EXPECT_EQ(hello["proto"], 1);
    EXPECT_EQ(hello["proto_minor"], 4);
    EXPECT_EQ(hello["gyroscope"], false);
    EXPECT_EQ(hello["gyro"], false);
    EXPECT_EQ(hello["temperature"], false);
    EXPECT_EQ(hello["temp"], false);
    // t_ns is the IIO timestamp, CLOCK_REALTIME as the driver's default names it.
    EXPECT_EQ(hello["clock"], "realtime");
    EXPECT_EQ(hello["device"], "mpu6050");
    EXPECT_EQ(hello["rate_hz"], 50);
    EXPECT_EQ(hello["units"], "m/s^2");
    EXPECT_EQ(hello["calibrated"], true);
    EXPECT_EQ(hello["calibration_id"], "2026-01-01");
    EXPECT_EQ(hello["format"], "json");
    ClientView view;
    view.latencyMs = 1000.0 / 333;
    EXPECT_EQ(nlohmann::json::parse(helloJson({"mpu6050", 333, true, ""}, view))["latency_ms"],
              3.003);
    const auto uncalibrated = nlohmann::json::parse(helloJson({"mpu6050", 50, false, ""}, {}));
    EXPECT_TRUE(uncalibrated["calibration_id"].is_null());
}

TEST(Protocol, ErrorEscapesWhateverTheClientSent) {
    const std::string text = errorJson("bad-json", std::string("a\"b\xff\n", 5));
    const auto json = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(json.is_discarded()) << text;
    EXPECT_EQ(json["class"], "ERROR");
    EXPECT_EQ(json["code"], "bad-json");
    EXPECT_EQ(text.find('\n'), std::string::npos);
}

TEST(Protocol, TemperatureOnlyForClientsThatAsk) {
    Reading r = sampleReading();
    r.temperatureC = 31.41592;
    std::string plain, json, none;
    appendAccelJson(plain, r, false);
    appendAccelJson(json, r, false, true);
    EXPECT_EQ(plain.find("temp_c"), std::string::npos);
    EXPECT_EQ(json, R"({"class":"ACCEL","seq":42,"t_ns":1700000000123456789,)"
                    R"("x":0.012346,"y":-9.80665,"z":0.5,"temp_c":31.416})"
                    "\n");
    // A device without the channel: null, which JSON can spell (NaN it cannot).
    appendAccelJson(none, sampleReading(), true, true);
    EXPECT_NE(none.find(R"(,"temp_c":null})"), std::string::npos) << none;

    std::string binary, binaryRaw;
    appendAccelBinary(binary, r, false, true);
    appendAccelBinary(binaryRaw, r, true, true);
    ASSERT_EQ(binary.size(), binary::kAccelTempSize);
    EXPECT_EQ(binary[3], 4);
    EXPECT_EQ(u16(binary, 4), binary::kAccelTempSize);
    EXPECT_EQ(f32(binary, 32), 0.5f);
    EXPECT_EQ(f32(binary, 36), 31.41592f);
    ASSERT_EQ(binaryRaw.size(), binary::kAccelRawTempSize);
    EXPECT_EQ(binaryRaw[3], 5);
    EXPECT_EQ(u16(binaryRaw, 4), binary::kAccelRawTempSize);
    EXPECT_EQ(int16_t(u16(binaryRaw, 52)), 1000);
    EXPECT_EQ(f32(binaryRaw, 56), 31.41592f);

    const auto hello = nlohmann::json::parse(
        helloJson({.device = "mpu6050", .rateHz = 50, .state = "streaming", .temperature = true},
                  {.temp = true}));
    EXPECT_EQ(hello["temperature"], true);
    EXPECT_EQ(hello["temp"], true);
    const auto device =
        nlohmann::json::parse(deviceJson({.device = "mpu6050", .rateHz = 50, .temperature = true}));
    EXPECT_EQ(device["temperature"], true);
}

// `record` is the record `base` of another type with more appended at
// `offset`, base's end: `size` bytes of type `type`, base's fields the same.
void expectExtends(const std::string& record, const std::string& base, unsigned type, size_t size,
                   size_t offset) {
    EXPECT_EQ(record.size(), size);
    EXPECT_EQ(offset, base.size());
    EXPECT_EQ(record.substr(8, base.size() - 8), base.substr(8));
    EXPECT_EQ(uint8_t(record[ACCELCAL_WIRE_OFFSET_TYPE]), type);
    EXPECT_EQ(u16(record, ACCELCAL_WIRE_OFFSET_LENGTH), size);
}

void expectFloats(const std::string& record, size_t at, const std::array<float, 3>& want) {
    for (size_t i = 0; i < 3; ++i)
        EXPECT_EQ(f32(record, at + 4 * i), want[i]) << "at " << at + 4 * i;
}

TEST(Protocol, GyroOnlyForClientsThatAsk) {
    Reading r = sampleReading();
    r.temperatureC = 31.25;
    std::string plain, raw, before, beforeRaw;
    appendAccelJson(plain, r, false, true);
    appendAccelJson(raw, r, true, false);
    const Reading noGyro = r;
    r.gyro = std::array<double, 3>{0.0123456789, -1.5, 0};
    // A client that does not ask gets exactly the bytes it got before.
    appendAccelJson(before, r, false, true);
    appendAccelJson(beforeRaw, r, true, false);
    EXPECT_EQ(before, plain);
    EXPECT_EQ(beforeRaw, raw);
    for (bool rawFlag : {false, true})
        for (bool temp : {false, true}) {
            std::string a, b;
            appendAccelBinary(a, noGyro, rawFlag, temp);
            appendAccelBinary(b, r, rawFlag, temp);
            EXPECT_EQ(a, b);
        }

    std::string json;
    appendAccelJson(json, r, false, false, true);
    EXPECT_EQ(json, R"({"class":"ACCEL","seq":42,"t_ns":1700000000123456789,)"
                    R"("x":0.012346,"y":-9.80665,"z":0.5,"gx":0.012346,"gy":-1.5,"gz":0})"
                    "\n");
    std::string all;
    appendAccelJson(all, r, true, true, true);
    EXPECT_NE(all.find(R"(,"temp_c":31.25,"gx":0.012346,"gy":-1.5,"gz":0})"), std::string::npos)
        << all;
    // A device without a gyro: null, as the temperature.
    std::string none;
    appendAccelJson(none, noGyro, false, false, true);
    EXPECT_NE(none.find(R"(,"gx":null,"gy":null,"gz":null})"), std::string::npos) << none;

    struct Case {
        bool raw, temp;
        unsigned type;
        size_t size, offset;
    };
    for (const Case& c :
         {Case{false, false, ACCELCAL_WIRE_ACCEL_GYRO, ACCELCAL_WIRE_ACCEL_GYRO_SIZE,
               ACCELCAL_WIRE_OFFSET_GYRO},
          Case{true, false, ACCELCAL_WIRE_ACCEL_RAW_GYRO, ACCELCAL_WIRE_ACCEL_RAW_GYRO_SIZE,
               ACCELCAL_WIRE_OFFSET_RAW_GYRO},
          Case{false, true, ACCELCAL_WIRE_ACCEL_TEMP_GYRO, ACCELCAL_WIRE_ACCEL_TEMP_GYRO_SIZE,
               ACCELCAL_WIRE_OFFSET_TEMP_GYRO},
          Case{true, true, ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO,
               ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_SIZE, ACCELCAL_WIRE_OFFSET_RAW_TEMP_GYRO}}) {
        SCOPED_TRACE(c.type);
        std::string out, without;
        appendAccelBinary(out, r, c.raw, c.temp, true);
        appendAccelBinary(without, r, c.raw, c.temp, false);
        ASSERT_EQ(out.size(), c.size);
        expectExtends(out, without, c.type, c.size,
                      c.offset); // the record without it, then the gyro
        expectFloats(out, c.offset, {0.0123456789f, -1.5f, 0.0f});
        std::string nan;
        appendAccelBinary(nan, noGyro, c.raw, c.temp, true);
        EXPECT_TRUE(std::isnan(f32(nan, c.offset + 4)));
    }

    const auto hello = nlohmann::json::parse(helloJson(
        {.device = "mpu6050", .rateHz = 50, .state = "streaming", .gyro = true}, {.gyro = true}));
    EXPECT_EQ(hello["gyroscope"], true);
    EXPECT_EQ(hello["gyro"], true);
    EXPECT_EQ(nlohmann::json::parse(deviceJson({.device = "mpu6050", .gyro = true}))["gyroscope"],
              true);
    EXPECT_EQ(nlohmann::json::parse(watchJson({}, {.gyro = true}))["gyro"], true);
    auto command = parseCommand(R"({"cmd":"watch","gyro":true})");
    ASSERT_TRUE(command);
    EXPECT_EQ(std::get<WatchCommand>(*command).gyro, true);
    auto bad = parseCommand(R"({"cmd":"watch","gyro":"yes"})");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, "bad-argument");
}

// Every record a minor-3 client can get (JSON and binary; raw, temp and gyro
// on and off) for readings with and without a gyro, in one string: with the
// gyro's uncorrected part in the readings, which such a client never asks for.
std::string everyMinor3Record() {
    std::vector<Reading> readings(3);
    readings[0].seq = 42;
    readings[0].timestampNs = 1700000000123456789;
    readings[0].corrected = {0.0123456789, -9.80665, 0.5};
    readings[0].raw = {0.01196, -9.81032, 0.598};
    readings[0].counts = {20, -16405, 1000};
    readings[0].temperatureC = 31.25;
    readings[0].gyro = std::array<double, 3>{0.0123456789, -1.5, 0};
    readings[1] = readings[0];
    readings[1].gyro.reset();
    readings[1].temperatureC = std::numeric_limits<double>::quiet_NaN();
    readings[2].seq = UINT64_MAX;
    readings[2].timestampNs = INT64_MIN;
    readings[2].corrected = {-1.2345678901234567e300, 5e-7, -0.0};
    readings[2].raw = {9999.9999996, -0.0009995, 123.4565};
    readings[2].counts = {INT16_MIN, 0, INT16_MAX};
    readings[2].temperatureC = -40.1234567;
    readings[2].gyro = std::array<double, 3>{1e-9, -34.9, 1234.5678905};
    readings[0].gyroRaw = {0.03, -1.49, 0.02};
    readings[0].gyroCounts = {28, -1399, 19};
    readings[2].gyroRaw = {-0.5, 1e-7, 30};
    readings[2].gyroCounts = {INT16_MIN, 1, INT16_MAX};
    std::string out;
    for (const Reading& r : readings)
        for (bool raw : {false, true})
            for (bool temp : {false, true})
                for (bool gyro : {false, true}) {
                    appendAccelJson(out, r, raw, temp, gyro);
                    appendAccelBinary(out, r, raw, temp, gyro);
                }
    return out;
}

uint64_t fnv1a(std::string_view bytes) {
    uint64_t hash = 0xcbf29ce484222325;
    for (unsigned char c : bytes)
        hash = (hash ^ c) * 0x100000001b3;
    return hash;
}

// Protocol minor 4 adds the gyro uncorrected for clients that ask: those
// that do not get, byte for byte, what the encoder of minor 3 (commit
// 8faf7ba) wrote for the same readings: 5088 bytes of that digest.
TEST(Protocol, ClientsThatDoNotAskForTheRawGyroGetTheBytesOfMinor3) {
    const std::string all = everyMinor3Record();
    EXPECT_EQ(all.size(), 5088u);
    EXPECT_EQ(fnv1a(all), 0x828ecf0c994e464du);
    // And the first two records as they read.
    EXPECT_EQ(all.substr(0, all.find('\n') + 1),
              R"({"class":"ACCEL","seq":42,"t_ns":1700000000123456789,)"
              R"("x":0.012346,"y":-9.80665,"z":0.5})"
              "\n");
    EXPECT_EQ(all.substr(all.find('\n') + 1, binary::kHeaderSize),
              std::string("AC\x01\x01\x24\x00\x00\x00", 8)); // ACCEL, 36 bytes
}

TEST(Protocol, GyroRawAddsTheUncorrectedGyroAfterTheGyro) {
    Reading r = sampleReading();
    r.temperatureC = 31.25;
    r.gyro = std::array<double, 3>{0.0123456789, -1.5, 0};
    r.gyroRaw = {0.0323456789, -1.4812345674, 0.0212999999};
    r.gyroCounts = {30, -1391, 20};
    std::string json;
    appendAccelJson(json, r, false, false, true, true);
    EXPECT_EQ(json, R"({"class":"ACCEL","seq":42,"t_ns":1700000000123456789,)"
                    R"("x":0.012346,"y":-9.80665,"z":0.5,"gx":0.012346,"gy":-1.5,"gz":0,)"
                    R"("graw_x":0.032346,"graw_y":-1.481235,"graw_z":0.0213,)"
                    R"("gcounts":[30,-1391,20]})"
                    "\n");
    // It brings the gyro with it: asked for alone, the same line.
    std::string alone;
    appendAccelJson(alone, r, false, false, false, true);
    EXPECT_EQ(alone, json);
    // With everything: after raw, temp_c and the gyro.
    std::string all;
    appendAccelJson(all, r, true, true, true, true);
    EXPECT_NE(all.find(R"("counts":[20,-16405,1000],"temp_c":31.25,"gx":0.012346,"gy":-1.5,"gz":0,)"
                       R"("graw_x":0.032346,"graw_y":-1.481235,"graw_z":0.0213,)"
                       R"("gcounts":[30,-1391,20]})"),
              std::string::npos)
        << all;
    // A device without a gyro: null, as the gyro's own fields.
    Reading noGyro = r;
    noGyro.gyro.reset();
    std::string none;
    appendAccelJson(none, noGyro, false, false, true, true);
    EXPECT_NE(none.find(R"(,"gx":null,"gy":null,"gz":null,"graw_x":null,"graw_y":null,)"
                        R"("graw_z":null,"gcounts":null})"),
              std::string::npos)
        << none;
    EXPECT_FALSE(nlohmann::json::parse(none, nullptr, false).is_discarded());

    struct Case {
        bool raw, temp;
        unsigned type, gyroType;
        size_t size, offset;
    };
    for (const Case& c :
         {Case{false, false, ACCELCAL_WIRE_ACCEL_GYRO_RAW, ACCELCAL_WIRE_ACCEL_GYRO,
               ACCELCAL_WIRE_ACCEL_GYRO_RAW_SIZE, ACCELCAL_WIRE_OFFSET_GYRO_RAW},
          Case{true, false, ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW, ACCELCAL_WIRE_ACCEL_RAW_GYRO,
               ACCELCAL_WIRE_ACCEL_RAW_GYRO_RAW_SIZE, ACCELCAL_WIRE_OFFSET_RAW_GYRO_RAW},
          Case{false, true, ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW, ACCELCAL_WIRE_ACCEL_TEMP_GYRO,
               ACCELCAL_WIRE_ACCEL_TEMP_GYRO_RAW_SIZE, ACCELCAL_WIRE_OFFSET_TEMP_GYRO_RAW},
          Case{true, true, ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW, ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO,
               ACCELCAL_WIRE_ACCEL_RAW_TEMP_GYRO_RAW_SIZE,
               ACCELCAL_WIRE_OFFSET_RAW_TEMP_GYRO_RAW}}) {
        SCOPED_TRACE(c.type);
        std::string out, gyroOnly, alsoAlone;
        appendAccelBinary(out, r, c.raw, c.temp, true, true);
        appendAccelBinary(gyroOnly, r, c.raw, c.temp, true, false);
        appendAccelBinary(alsoAlone, r, c.raw, c.temp, false, true);
        EXPECT_EQ(alsoAlone, out);
        ASSERT_EQ(out.size(), c.size);
        EXPECT_EQ(uint8_t(gyroOnly[ACCELCAL_WIRE_OFFSET_TYPE]), c.gyroType);
        // The gyro record, then the uncorrected part, laid out as ACCEL_RAW's.
        expectExtends(out, gyroOnly, c.type, c.size, c.offset);
        EXPECT_EQ(c.size, gyroOnly.size() + ACCELCAL_WIRE_GYRO_RAW_SIZE);
        expectFloats(out, c.offset, {0.0323456789f, -1.4812345674f, 0.0212999999f});
        const size_t counts = c.offset + ACCELCAL_WIRE_GYRO_RAW_OFFSET_COUNTS;
        EXPECT_EQ(int16_t(u16(out, counts)), 30);
        EXPECT_EQ(int16_t(u16(out, counts + 2)), -1391);
        EXPECT_EQ(int16_t(u16(out, counts + 4)), 20);
        EXPECT_EQ(u16(out, counts + 6), 0);
        EXPECT_EQ(counts + 8, c.size);
        std::string nan;
        appendAccelBinary(nan, noGyro, c.raw, c.temp, true, true);
        ASSERT_EQ(nan.size(), c.size);
        EXPECT_TRUE(std::isnan(f32(nan, c.offset)) && std::isnan(f32(nan, c.offset + 8)));
        EXPECT_EQ(u16(nan, counts), 0);
    }

    // HELLO and WATCH say it, and "gyro" as the records have it.
    const auto hello = nlohmann::json::parse(
        helloJson({.device = "mpu6050", .rateHz = 50, .state = "streaming", .gyro = true},
                  {.gyroRaw = true}));
    EXPECT_EQ(hello["proto_minor"], 4);
    EXPECT_EQ(hello["gyro_raw"], true);
    EXPECT_EQ(hello["gyro"], true);
    const auto watch = nlohmann::json::parse(watchJson({}, {}));
    EXPECT_EQ(watch["gyro_raw"], false);
    EXPECT_EQ(watch["gyro"], false);
    EXPECT_EQ(nlohmann::json::parse(watchJson({}, {.gyroRaw = true}))["gyro_raw"], true);

    auto command = parseCommand(R"({"cmd":"watch","gyro_raw":true})");
    ASSERT_TRUE(command);
    EXPECT_EQ(std::get<WatchCommand>(*command).gyroRaw, true);
    EXPECT_FALSE(std::get<WatchCommand>(*command).gyro);
    EXPECT_FALSE(std::get<WatchCommand>(*parseCommand(R"({"cmd":"watch"})")).gyroRaw);
    for (const char* bad :
         {R"({"cmd":"watch","gyro_raw":1})", R"({"cmd":"watch","gyro_raw":"true"})",
          R"({"cmd":"watch","gyro_raw":null})", R"({"cmd":"watch","gyro_raw":[true]})"}) {
        auto refused = parseCommand(bad);
        ASSERT_FALSE(refused) << bad;
        EXPECT_EQ(refused.error().code, "bad-argument");
        EXPECT_EQ(refused.error().message, R"("gyro_raw" must be true or false)");
    }
}

TEST(Protocol, ParsesWatchTemp) {
    auto command = parseCommand(R"({"cmd":"watch","temp":true})");
    ASSERT_TRUE(command);
    EXPECT_EQ(std::get<WatchCommand>(*command).temp, true);
    auto bad = parseCommand(R"({"cmd":"watch","temp":1})");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, "bad-argument");
}

TEST(Protocol, ParsesWatch) {
    auto command = parseCommand(R"({"cmd":"watch","rate_hz":10,"raw":true,"format":"binary"})");
    ASSERT_TRUE(command);
    const auto& watch = std::get<WatchCommand>(*command);
    EXPECT_EQ(watch.rateHz, 10.0);
    EXPECT_EQ(watch.raw, true);
    EXPECT_EQ(watch.format, WireFormat::Binary);
    EXPECT_FALSE(watch.enable);
    EXPECT_FALSE(watch.latencyMs);
    command = parseCommand(R"({"cmd":"watch","latency_ms":2})");
    ASSERT_TRUE(command);
    EXPECT_EQ(std::get<WatchCommand>(*command).latencyMs, 2.0);
    for (const char* bad :
         {R"({"cmd":"watch","latency_ms":-2})", R"({"cmd":"watch","latency_ms":"2"})",
          R"({"cmd":"watch","latency_ms":null})"}) {
        auto refused = parseCommand(bad);
        ASSERT_FALSE(refused) << bad;
        EXPECT_EQ(refused.error().code, "bad-argument");
    }
}

TEST(Protocol, LatencyIsGrantedInWholeSamplePeriods) {
    // The default rounds to the nearest period, a request down, one period
    // at least, the default at most.
    EXPECT_EQ(latencyFor(1000, 40, 0).samples, 40u);
    EXPECT_EQ(latencyFor(50, 40, 0).samples, 2u);
    EXPECT_EQ(latencyFor(4, 40, 0).samples, 1u); // one period (250 ms) is the least
    EXPECT_DOUBLE_EQ(latencyFor(4, 40, 0).ms, 250);
    EXPECT_EQ(latencyFor(1000, 40, 2).samples, 2u);
    EXPECT_DOUBLE_EQ(latencyFor(1000, 40, 2).ms, 2);
    EXPECT_EQ(latencyFor(1000, 40, 2.999).samples, 2u);
    EXPECT_EQ(latencyFor(1000, 40, 0.1).samples, 1u);
    EXPECT_EQ(latencyFor(1000, 40, 1e300).samples, 40u);
    EXPECT_EQ(latencyFor(333, 40, 0).samples, 13u);
    EXPECT_NEAR(latencyFor(333, 40, 0).ms, 39.039, 1e-3);
    // The rate unknown: no samples, the request bounded by the default.
    EXPECT_EQ(latencyFor(0, 40, 2).samples, 0u);
    EXPECT_DOUBLE_EQ(latencyFor(0, 40, 2).ms, 2);
    EXPECT_DOUBLE_EQ(latencyFor(0, 40, 100).ms, 40);
}

TEST(Protocol, IgnoresUnknownKeysForNewerClients) {
    auto command = parseCommand(R"({"cmd":"watch","future":[1,2],"enable":false})");
    ASSERT_TRUE(command);
    EXPECT_EQ(std::get<WatchCommand>(*command).enable, false);
}

TEST(Protocol, PingEchoesItsId) {
    auto command = parseCommand(R"({"cmd":"ping","id":"x1"})");
    ASSERT_TRUE(command);
    EXPECT_EQ(pongJson(std::get<PingCommand>(*command).idJson), R"({"class":"PONG","id":"x1"})");
    EXPECT_EQ(pongJson(""), R"({"class":"PONG"})");
    EXPECT_TRUE(std::holds_alternative<HelloCommand>(*parseCommand(R"({"cmd":"hello"})")));
}

TEST(Protocol, RejectsMalformedCommandsWithACode) {
    const std::pair<const char*, const char*> cases[] = {
        {"garbage", "bad-json"},
        {R"({"cmd":"watch")", "bad-json"},
        {"[1,2]", "bad-json"},
        {R"({"command":"watch"})", "bad-command"},
        {R"({"cmd":7})", "bad-command"},
        {R"({"cmd":"fly"})", "unknown-command"},
        {R"({"cmd":"watch","rate_hz":-1})", "bad-argument"},
        {R"({"cmd":"watch","rate_hz":"10"})", "bad-argument"},
        {R"({"cmd":"watch","raw":1})", "bad-argument"},
        {R"({"cmd":"watch","format":"xml"})", "bad-argument"},
        {R"({"cmd":"ping","id":{}})", "bad-argument"},
    };
    for (const auto& [line, code] : cases) {
        auto command = parseCommand(line);
        ASSERT_FALSE(command) << line;
        EXPECT_EQ(command.error().code, code) << line;
        EXPECT_FALSE(command.error().message.empty());
    }
}

TEST(Protocol, DecimationRoundsToTheNearestDivisor) {
    EXPECT_EQ(decimationFor(1000, 10), 100u);
    EXPECT_EQ(decimationFor(50, 10), 5u);
    EXPECT_EQ(decimationFor(50, 15), 3u);
    EXPECT_EQ(decimationFor(50, 50), 1u);
    EXPECT_EQ(decimationFor(50, 200), 1u);
    EXPECT_EQ(decimationFor(50, 0), 1u);
    EXPECT_EQ(decimationFor(0, 10), 1u);
}

} // namespace
} // namespace accel::stream
