// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The gyroscope through the libiio sources, against the emulated MPU6050
 * (real libiio 0.24, inside tests/emulator/emulated-mpu6050): anglvel x/y/z
 * in the same records as the acceleration, their scale, the config switch
 * that turns them off, and a part without them streaming as it always has.
 */
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "emu_control.h"
#include "emulator_test.h"
#include "sensor/sample_source.h"
#include "source_capture.h"

namespace accel {
namespace {

using test::Capture;
using test::EmuControl;
using test::meanCounts;
using test::readSamples;

constexpr double kScale2000Dps = 0.001064724; // the driver's default in_anglvel_scale
constexpr double kScale250Dps = 0.000133090;

std::array<double, 3> meanGyro(std::span<const Sample> samples) {
    std::array<double, 3> m{};
    for (const Sample& s : samples)
        for (size_t i = 0; i < 3; ++i)
            m[i] += (*s.gyroCounts)[i];
    for (double& v : m)
        v /= double(samples.size());
    return m;
}

std::vector<std::string> scanOf(EmuControl& emu) {
    Result<nlohmann::json> status = emu.status();
    EXPECT_TRUE(status);
    return status ? (*status)["scan"].get<std::vector<std::string>>() : std::vector<std::string>{};
}

class GyroDevice : public test::EmulatorTest {
protected:
    std::unique_ptr<SampleSource> openStarted(SourceConfig config = {}) {
        return EmulatorTest::openStarted(50, std::move(config));
    }

    // The gyro's noise-free counts now, as the emulator computes them.
    std::array<double, 3> trueGyroCounts() {
        Result<nlohmann::json> status = emu_->status();
        EXPECT_TRUE(status);
        return status ? (*status)["true_gyro_counts"].get<std::array<double, 3>>()
                      : std::array<double, 3>{};
    }
};

TEST_F(GyroDevice, BufferedCarriesTheGyroInTheSameRecords) {
    auto source = openStarted();
    ASSERT_TRUE(source);
    EXPECT_TRUE(source->info().gyro);
    EXPECT_DOUBLE_EQ(source->info().gyroScale, kScale2000Dps);
    EXPECT_TRUE(source->info().temperature);
    Capture c = readSamples(*source, 100, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 100u);
    for (const Sample& s : c.samples)
        ASSERT_TRUE(s.gyroCounts);
    // The driver's full mask, accel + temp + gyro + timestamp: 24 bytes, no demux.
    EXPECT_EQ(scanOf(*emu_), (std::vector<std::string>{"in_accel_x", "in_accel_y", "in_accel_z",
                                                       "in_temp", "in_anglvel_x", "in_anglvel_y",
                                                       "in_anglvel_z", "in_timestamp"}));
    for (size_t i = 1; i < c.samples.size(); ++i)
        EXPECT_EQ(c.samples[i].timestampNs - c.samples[i - 1].timestampNs, 20'000'000);
    // At rest the gyro reads its bias (0.4 count of noise at 50 Hz).
    const std::array<double, 3> bias = trueGyroCounts();
    const std::array<double, 3> got = meanGyro(c.samples);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(got[i], bias[i], 0.3) << "axis " << i;
        EXPECT_NEAR(got[i] * kScale2000Dps, truth_["gyro"]["bias"][i].get<double>(),
                    0.6 * kScale2000Dps);
    }
    // The accelerometer is unchanged beside it.
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {0, 0, 1}, 0.000598);
    EXPECT_NEAR(meanCounts(c.samples)[2], want[2], 15);
}

TEST_F(GyroDevice, BufferedGyroFollowsASpinFromItsMark) {
    auto source = openStarted();
    ASSERT_TRUE(source);
    Capture before = readSamples(*source, 10, 5);
    ASSERT_FALSE(before.error) << before.error->message;
    Result<std::string> reply = emu_->command("rotate 0.3 0 -1.2 2");
    ASSERT_TRUE(reply) << reply.error().message;
    const int64_t markNs = std::stoll(reply->substr(reply->find("t_ns=") + 5));
    // What the truth says the gyro reads: gain w + bias (at 25 degC), in counts.
    const std::array<double, 3> omega{0.3, 0, -1.2};
    std::array<double, 3> spinning{};
    for (size_t i = 0; i < 3; ++i) {
        double w = truth_["gyro"]["bias"][i].get<double>();
        for (size_t j = 0; j < 3; ++j)
            w += truth_["gyro"]["gain"][i][j].get<double>() * omega[j];
        spinning[i] = w / kScale2000Dps;
    }
    Capture c = readSamples(*source, 150, 6);
    ASSERT_FALSE(c.error) << c.error->message;
    std::vector<Sample> during;
    for (const Sample& s : c.samples)
        if (s.timestampNs >= markNs && s.timestampNs < markNs + 2'000'000'000)
            during.push_back(s);
    ASSERT_EQ(during.size(), 100u); // 2 s at 50 Hz, from the mark's sample on
    EXPECT_EQ(during.front().timestampNs, markNs);
    const std::array<double, 3> got = meanGyro(during);
    for (size_t i = 0; i < 3; ++i)
        EXPECT_NEAR(got[i], spinning[i], 0.3) << "axis " << i;
    // -1.2 rad/s about z through a gain of 1 +- 3 %: about -1127 counts.
    EXPECT_NEAR(got[2] * kScale2000Dps, -1.2, 0.05);
}

TEST_F(GyroDevice, ConfigTurnsTheGyroOff) {
    SourceConfig config;
    config.gyroscope = false;
    auto source = openStarted(config);
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().gyro);
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    for (const Sample& s : c.samples)
        EXPECT_FALSE(s.gyroCounts);
    // What accelcald asked for before the gyro: accel + temp + timestamp.
    EXPECT_EQ(scanOf(*emu_), (std::vector<std::string>{"in_accel_x", "in_accel_y", "in_accel_z",
                                                       "in_temp", "in_timestamp"}));
}

TEST_F(GyroDevice, BufferedScaleIsReadAtEveryStart) {
    auto source = openStarted();
    ASSERT_TRUE(source);
    source->stop();
    std::ofstream("/sys/bus/iio/devices/iio:device0/in_anglvel_scale") << "0.000133090";
    ASSERT_TRUE(emu_->command("rotate 0 0 0.5 30"));
    ASSERT_TRUE(source->start(50));
    EXPECT_DOUBLE_EQ(source->info().gyroScale, kScale250Dps);
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    // 0.5 rad/s at +-250 deg/s: about 3760 counts, through the gain.
    EXPECT_NEAR(meanGyro(c.samples)[2] * kScale250Dps, 0.5, 0.02);
}

TEST_F(GyroDevice, MalformedGyroScaleLeavesTheAccelerometerStreaming) {
    for (const char* bad : {"1e308", "nan", "0.5", "-0.001064724", "garbage"}) {
        ASSERT_TRUE(emu_->command(std::string("attr in_anglvel_scale ") + bad));
        auto source = openStarted();
        ASSERT_TRUE(source) << bad;
        EXPECT_FALSE(source->info().gyro) << bad;
        Capture c = readSamples(*source, 10, 5);
        ASSERT_FALSE(c.error) << c.error->message;
        ASSERT_EQ(c.samples.size(), 10u) << bad;
        EXPECT_FALSE(c.samples.back().gyroCounts) << bad;
        EXPECT_EQ(scanOf(*emu_).size(), 5u) << bad; // accel, temp, timestamp
        ASSERT_TRUE(emu_->command("restore"));
    }
}

TEST_F(GyroDevice, MalformedGyroScanTypeLeavesTheAccelerometerStreaming) {
    ASSERT_TRUE(emu_->command("attr scan_elements/in_anglvel_y_type le:u64/64>>0"));
    auto source = openStarted();
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().gyro);
    Capture c = readSamples(*source, 10, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 10u);
    EXPECT_FALSE(c.samples.back().gyroCounts);
}

// --no-buffer: the raw attributes, gyro included.
TEST_F(GyroDevice, PolledReadsTheGyroRawAttributes) {
    ASSERT_TRUE(emu_->command("rotate -0.8 0 0 60"));
    auto source = openStarted();
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().buffered);
    EXPECT_TRUE(source->info().gyro);
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    for (const Sample& s : c.samples)
        ASSERT_TRUE(s.gyroCounts);
    EXPECT_NEAR(meanGyro(c.samples)[0], trueGyroCounts()[0], 2);
}

TEST_F(GyroDevice, PolledGarbageGyroRawDropsTheGyroNotTheSample) {
    ASSERT_TRUE(emu_->command("attr in_anglvel_z_raw 99999"));
    auto source = openStarted();
    ASSERT_TRUE(source);
    Capture c = readSamples(*source, 10, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 10u);
    for (const Sample& s : c.samples)
        EXPECT_FALSE(s.gyroCounts);
    EXPECT_GE(source->stats().readErrors, 10u);
}

// --no-gyro: an accelerometer alone streams exactly as before the gyro.
TEST_F(GyroDevice, AbsentGyroStreamsTheAccelerometerAsBefore) {
    auto source = openStarted();
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().gyro);
    EXPECT_EQ(source->info().gyroScale, 0);
    Capture c = readSamples(*source, 50, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 50u);
    for (const Sample& s : c.samples)
        EXPECT_FALSE(s.gyroCounts);
    Result<nlohmann::json> status = emu_->status();
    ASSERT_TRUE(status);
    EXPECT_EQ((*status)["record_bytes"].get<int>(), 16);
    EXPECT_EQ(scanOf(*emu_), (std::vector<std::string>{"in_accel_x", "in_accel_y", "in_accel_z",
                                                       "in_temp", "in_timestamp"}));
    for (size_t i = 1; i < c.samples.size(); ++i)
        EXPECT_EQ(c.samples[i].timestampNs - c.samples[i - 1].timestampNs, 20'000'000);
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {0, 0, 1}, 0.000598);
    EXPECT_NEAR(meanCounts(c.samples)[2], want[2], 15);
}

} // namespace
} // namespace accel
