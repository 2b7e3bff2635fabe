// SPDX-License-Identifier: LGPL-2.1-or-later
// calib-wizard thermal's pure parts: the recording's format, the interval
// means of still readings and the progress line.
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "commands/thermal_averager.h"
#include "commands/thermal_recording.h"
#include "fit/gravity.h"
#include "views/thermal_report.h"

namespace accel::cli {
namespace {

ThermalRecordingHeader header() {
    return {"mpu6050", 0.000598, 10, 1765533600000000};
}

std::string recording(size_t intervals) {
    std::string text = formatHeaderLine(header());
    for (size_t i = 0; i < intervals; ++i)
        text += formatIntervalLine({uint64_t{1765533600000000} + uint64_t{i} * 10000000,
                                    25.0 + 0.1 * double(i), Vec3(0.1, -0.05, 9.81), 500});
    return text;
}

TEST(ThermalRecording, RoundTripsItsLines) {
    const auto data = parseThermalRecording(recording(3), "r");
    ASSERT_TRUE(data) << data.error().message;
    EXPECT_EQ(data->header.device, "mpu6050");
    EXPECT_DOUBLE_EQ(data->header.scale, 0.000598);
    ASSERT_EQ(data->intervals.size(), 3u);
    EXPECT_NEAR(data->intervals[2].temperatureC, 25.2, 1e-9);
    EXPECT_NEAR(data->intervals[1].v[2], 9.81, 1e-9);
    EXPECT_EQ(data->intervals[0].count, 500u);
    EXPECT_NEAR(data->spanC(), 0.2, 1e-9);
    EXPECT_FALSE(data->partialLineDropped);
    EXPECT_EQ(data->completeBytes, recording(3).size());
}

TEST(ThermalRecording, DropsAPartialLastLineAndSaysSo) {
    const std::string whole = recording(3);
    const std::string cut = whole.substr(0, whole.size() - 7);
    const auto data = parseThermalRecording(cut, "r");
    ASSERT_TRUE(data);
    EXPECT_TRUE(data->partialLineDropped);
    EXPECT_EQ(data->intervals.size(), 2u);
    EXPECT_EQ(cut.substr(0, data->completeBytes), recording(2));
}

TEST(ThermalRecording, RefusesWhatIsNotARecordingNamingTheLine) {
    auto message = [](const std::string& text) {
        const auto data = parseThermalRecording(text, "r");
        EXPECT_FALSE(data);
        EXPECT_EQ(data ? ExitCode::Ok : data.error().code, ExitCode::BadInput);
        return data ? std::string() : data.error().message;
    };
    EXPECT_EQ(message(""), "r: empty: not a thermal recording");
    EXPECT_EQ(message("{\"format\":\"acc"), "r: cut short in its first line: not a thermal "
                                            "recording");
    EXPECT_NE(message("{\"format\":\"accelcal-capture/1\"}\n").find("line 1: not a thermal"),
              std::string::npos);
    // A header, then a bad second line: what the message says of it.
    const std::string head = formatHeaderLine(header());
    const std::pair<std::string, const char*> badLines[] = {
        {"nonsense", "line 2: not a JSON object"},
        {R"({"t_us":1,"temp_c":900,"v":[0,0,9.8],"n":5})", "line 2: \"temp_c\""},
        {R"({"t_us":1,"temp_c":25,"v":[0,0,1e300],"n":5})", "each a reading in m/s^2"},
        {R"({"t_us":1,"temp_c":25,"v":[0,0],"n":5})", "\"v\" is not three numbers"},
        {R"({"t_us":1,"temp_c":25,"v":[0,0,9.8],"n":0})", "\"n\""},
        {std::string(kMaxRecordingLine + 1, ' '), "longer than"},
    };
    for (const auto& [line, says] : badLines)
        EXPECT_NE(message(head + line + "\n").find(says), std::string::npos) << says;
    // Control characters from the file never reach the terminal.
    EXPECT_EQ(message("\x1b[2J\n").find('\x1b'), std::string::npos);
}

// accelcal-thermal/2 (issue 24): the gyro's uncorrected mean on every line.
TEST(ThermalRecording, VersionTwoCarriesTheGyroAndOneStaysWithout) {
    ThermalRecordingHeader v2 = header();
    v2.version = 2;
    std::string text = formatHeaderLine(v2);
    EXPECT_NE(text.find("\"format\":\"accelcal-thermal/2\""), std::string::npos) << text;
    ThermalInterval interval{1765533610000000, 25.5, Vec3(0.1, -0.05, 9.81), 500};
    interval.gyro = Vec3(0.0261, -0.0402, 0.013912345);
    const std::string line = formatIntervalLine(interval);
    EXPECT_LE(line.size(), kMaxRecordingLine);
    text += line;
    const auto data = parseThermalRecording(text, "r");
    ASSERT_TRUE(data) << data.error().message;
    EXPECT_EQ(data->header.version, 2);
    ASSERT_TRUE(data->intervals[0].gyro);
    EXPECT_NEAR(data->intervals[0].gyro->z(), 0.013912345, 1e-12);
    // /1 as before: no "g" written, none read (a /1 line's "g" is ignored).
    EXPECT_EQ(recording(1).find("\"g\""), std::string::npos);
    const auto v1 = parseThermalRecording(formatHeaderLine(header()) + line, "r");
    ASSERT_TRUE(v1) << v1.error().message;
    EXPECT_EQ(v1->header.version, 1);
    EXPECT_FALSE(v1->intervals[0].gyro);
    // A /2 line without its gyro, or with one no gyro gives: refused.
    for (const char* bad : {R"({"t_us":1,"temp_c":25,"v":[0,0,9.8],"n":5})",
                            R"({"t_us":1,"temp_c":25,"v":[0,0,9.8],"g":[0,0],"n":5})",
                            R"({"t_us":1,"temp_c":25,"v":[0,0,9.8],"g":[0,0,1e9],"n":5})",
                            R"({"t_us":1,"temp_c":25,"v":[0,0,9.8],"g":[0,"x",0],"n":5})"}) {
        const auto refused = parseThermalRecording(formatHeaderLine(v2) + bad + "\n", "r");
        ASSERT_FALSE(refused) << bad;
        EXPECT_NE(refused.error().message.find("line 2: \"g\" is not three numbers"),
                  std::string::npos)
            << refused.error().message;
    }
    // Any other format name is still refused, naming both.
    const auto other = parseThermalRecording("{\"format\":\"accelcal-thermal/3\"}\n", "r");
    ASSERT_FALSE(other);
    EXPECT_NE(other.error().message.find("accelcal-thermal/2"), std::string::npos);
}

// Readings at 100 Hz with MPU6050-like noise, the board at rest.
struct Board {
    std::mt19937 rng{7};
    std::normal_distribution<double> noise{0, 0.02};
    int64_t t = 0;
    Vec3 at(const Vec3& mean) {
        t += 10'000'000;
        return mean + Vec3(noise(rng), noise(rng), noise(rng));
    }
};

TEST(ThermalAverager, AveragesStillReadingsPerInterval) {
    ThermalAverager averager(2.0);
    Board board;
    std::vector<ThermalInterval> intervals;
    for (int i = 0; i < 1000; ++i) {
        const Vec3 v = board.at(Vec3(0, 0, kStandardGravity));
        if (averager.add(board.t, v, 30 + i * 0.001) == ThermalAverager::Event::Interval)
            intervals.push_back(averager.interval());
    }
    ASSERT_GE(intervals.size(), 3u);
    for (const ThermalInterval& i : intervals) {
        EXPECT_NEAR(i.v[2], kStandardGravity, 0.01);
        EXPECT_GE(i.count, 200u);
        EXPECT_GT(i.temperatureC, 30);
    }
    EXPECT_EQ(averager.discarded(), 0u);
}

TEST(ThermalAverager, MotionDiscardsTheIntervalInProgress) {
    ThermalAverager averager(2.0);
    Board board;
    std::vector<ThermalInterval> intervals;
    int motions = 0;
    for (int i = 0; i < 1200; ++i) {
        Vec3 v = board.at(Vec3(0, 0, kStandardGravity));
        if (i >= 300 && i < 400) // a second of shaking, 1 m/s^2
            v += Vec3(std::sin(i * 0.7), std::cos(i * 0.9), 0);
        const auto event = averager.add(board.t, v, 30);
        motions += event == ThermalAverager::Event::Motion;
        if (event == ThermalAverager::Event::Interval) {
            intervals.push_back(averager.interval());
            EXPECT_NEAR(averager.interval().v.norm(), kStandardGravity, 0.01);
        }
    }
    EXPECT_EQ(motions, 1); // said once per episode
    EXPECT_EQ(averager.discarded(), 1u);
    EXPECT_GE(intervals.size(), 4u);
}

// The gyro's quietness is part of the rule: a turn about the vertical, which
// the accelerometer cannot see, is motion; the gyro's mean is averaged over
// the very readings V's is.
TEST(ThermalAverager, AveragesTheGyroAndATurnItAloneSeesIsMotion) {
    ThermalAverager averager(2.0);
    Board board;
    std::normal_distribution<double> gyroNoise(0, 0.0008); // 0.05 deg/s
    const Vec3 bias(0.0261, -0.0402, 0.0139);
    std::vector<ThermalInterval> intervals;
    int motions = 0;
    for (int i = 0; i < 1500; ++i) {
        const Vec3 v = board.at(Vec3(0, 0, kStandardGravity));
        Vec3 g = bias + Vec3(gyroNoise(board.rng), gyroNoise(board.rng), gyroNoise(board.rng));
        if (i >= 530 && i < 730) // two seconds turning at 6 deg/s about z
            g.z() += 0.105;
        const auto event = averager.add(board.t, v, 30, g);
        motions += event == ThermalAverager::Event::Motion;
        if (event == ThermalAverager::Event::Interval)
            intervals.push_back(averager.interval());
    }
    EXPECT_EQ(motions, 1);
    EXPECT_LE(averager.discarded(), 1u); // 0 when the turn began as an interval ended
    ASSERT_GE(intervals.size(), 4u);
    for (const ThermalInterval& i : intervals) {
        ASSERT_TRUE(i.gyro);
        EXPECT_NEAR((*i.gyro - bias).norm(), 0, 2e-4); // no interval holds the turn
    }
    // Shaking on the gyro alone (a motor nearby, 3 deg/s of noise): motion too.
    ThermalAverager shaken(2.0);
    std::normal_distribution<double> shake(0, 0.05);
    int shakenIntervals = 0;
    for (int i = 0; i < 600; ++i) {
        const Vec3 v = board.at(Vec3(0, 0, kStandardGravity));
        const Vec3 g = bias + Vec3(shake(board.rng), shake(board.rng), shake(board.rng));
        shakenIntervals += shaken.add(board.t, v, 30, g) == ThermalAverager::Event::Interval;
    }
    EXPECT_EQ(shakenIntervals, 0);
    // Without a gyro (a board without one): intervals as before, no gyro mean.
    ThermalAverager plain(2.0);
    bool any = false;
    for (int i = 0; i < 500; ++i)
        if (plain.add(board.t += 10'000'000, Vec3(0, 0, kStandardGravity), 30) ==
            ThermalAverager::Event::Interval) {
            any = true;
            EXPECT_FALSE(plain.interval().gyro);
        }
    EXPECT_TRUE(any);
}

TEST(ThermalProgress, EstimatesTheTimeLeftFromTheRate) {
    ThermalProgress p;
    p.wantedC = 10;
    p.lowC = 25;
    p.highC = p.temperatureC = 31;
    p.intervals = 40;
    EXPECT_FALSE(thermalSecondsLeft(p));
    EXPECT_NE(formatThermalProgress(p).find("rate: measuring"), std::string::npos);
    p.ratePerMinute = 0.5;
    ASSERT_TRUE(thermalSecondsLeft(p));
    EXPECT_NEAR(*thermalSecondsLeft(p), 8 * 60, 1e-6); // 4 degC at 0.5 degC/min
    EXPECT_EQ(formatThermalProgress(p), "31.00 degC, span 6.00 of 10 degC "
                                        "[############--------]  60%, +0.50 degC/min, about 8 "
                                        "min left; 40 intervals");
    // Cooling from the top: the span grows downwards from highC.
    p.lowC = 28;
    p.highC = 35;
    p.ratePerMinute = -1.0;
    EXPECT_NEAR(*thermalSecondsLeft(p), 6 * 60, 1e-6);
    p.ratePerMinute = 0.001;
    EXPECT_FALSE(thermalSecondsLeft(p));
    EXPECT_NE(formatThermalProgress(p).find("steady"), std::string::npos);
    p.lowC = 20;
    EXPECT_EQ(*thermalSecondsLeft(p), 0.0);
}

} // namespace
} // namespace accel::cli
