// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * The libiio sample source against the emulated MPU6050, through real
 * libiio 0.24.  Runs inside tests/emulator/emulated-mpu6050 (meson.build
 * picks the emulator options per test group with --gtest_filter).
 */
#include <cerrno>
#include <cmath>
#include <fstream>

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <time.h>

#include "emu_control.h"
#include "emulator_test.h"
#include "sensor/iio_buffered_source.h"
#include "sensor/sample_source.h"
#include "source_capture.h"

namespace accel {
namespace {

using test::Capture;
using test::EmuControl;
using test::meanCounts;
using test::monoNs;
using test::readSamples;

constexpr const char* kDevDir = "/sys/bus/iio/devices/iio:device0";
// The accelerometer alone (accelcald.conf gyroscope = false).
const SourceConfig kAccelOnly{"local:", "", false};

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

std::string readFile(const std::string& path) {
    std::ifstream in(path);
    std::string s;
    std::getline(in, s);
    return s;
}

class EmulatedDevice : public test::EmulatorTest {
protected:
    // Streams for `seconds` and checks that the emulator's records arrived
    // one by one: each timestamp exactly one period after the previous.
    void streamWithoutLoss(double rateHz, double seconds) {
        auto source = openStarted(rateHz);
        ASSERT_TRUE(source);
        EXPECT_TRUE(source->info().buffered);
        EXPECT_EQ(source->info().trigger, "mpu6050-dev0");
        EXPECT_DOUBLE_EQ(source->info().rateHz, rateHz);
        size_t wanted = size_t(rateHz * seconds);
        Capture c = readSamples(*source, wanted, seconds + 5);
        ASSERT_FALSE(c.error) << c.error->message;
        ASSERT_EQ(c.samples.size(), wanted);
        auto period = int64_t(std::llround(1e9 / rateHz));
        size_t bad = 0;
        for (size_t i = 1; i < c.samples.size(); ++i)
            bad += c.samples[i].timestampNs - c.samples[i - 1].timestampNs != period;
        EXPECT_EQ(bad, 0u) << "timestamp steps other than one period";
        SourceStats st = source->stats();
        EXPECT_EQ(st.samples, wanted);
        EXPECT_EQ(st.gaps, 0u);
        EXPECT_EQ(st.lostSamples, 0u);
        EXPECT_EQ(st.backwardSteps, 0u);
        EXPECT_EQ(st.overruns, 0u);
        Result<nlohmann::json> status = emu_->status();
        ASSERT_TRUE(status);
        EXPECT_EQ((*status)["dropped"].get<int>(), 0);
        EXPECT_GE((*status)["next_seq"].get<size_t>(), wanted);
        source->stop();
    }
};

// ---- buffered capture ------------------------------------------------------

TEST_F(EmulatedDevice, BufferedStreams50HzWithoutLossOrDuplicates) {
    streamWithoutLoss(50, 10);
}

TEST_F(EmulatedDevice, BufferedStreams200HzWithoutLossOrDuplicates) {
    streamWithoutLoss(200, 10);
}

TEST_F(EmulatedDevice, BufferedNeverBusyLoops) {
    // fd() must only be readable when read() has something to do: about one
    // wake-up per refill, plus the watchdog's tick every 0.5 s.  A level-
    // triggered fd left readable would show up as thousands of wake-ups.
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_EQ(source->info().bufferSamples, 2u);
    Capture c = readSamples(*source, 150, 10);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 150u);
    EXPECT_LE(c.wakeups, 150u + 10u);
}

TEST_F(EmulatedDevice, BufferedRefillFollowsTheLatencyAndKeepsStreaming) {
    // Set before start: the first buffer has it (2 ms at 1 kHz: 2 samples,
    // the kernel's watermark too), with about the same time of kernel buffer.
    Result<std::unique_ptr<SampleSource>> opened = openIioSource({});
    ASSERT_TRUE(opened) << opened.error().message;
    SampleSource& source = **opened;
    ASSERT_TRUE(source.setRefillLatency(std::chrono::milliseconds(2)));
    ASSERT_TRUE(source.start(1000));
    EXPECT_EQ(source.info().bufferSamples, 2u);
    EXPECT_GE(source.info().kernelSamples, 2000u);
    Capture before = readSamples(source, 200, 10);
    ASSERT_EQ(before.samples.size(), 200u);
    Result<nlohmann::json> status = emu_->status();
    ASSERT_TRUE(status);
    EXPECT_EQ((*status)["watermark"], 2);

    // While streaming: the buffer is re-created, what waited is kept, and
    // samples go on in order.
    ASSERT_TRUE(source.setRefillLatency(std::chrono::milliseconds(40)));
    EXPECT_EQ(source.info().bufferSamples, 40u);
    Capture after = readSamples(source, 200, 10);
    ASSERT_FALSE(after.error) << after.error->message;
    ASSERT_EQ(after.samples.size(), 200u);
    EXPECT_GT(after.samples.front().timestampNs, before.samples.back().timestampNs);
    for (size_t i = 1; i < after.samples.size(); ++i)
        ASSERT_GT(after.samples[i].timestampNs, after.samples[i - 1].timestampNs);
    status = emu_->status();
    ASSERT_TRUE(status);
    EXPECT_EQ((*status)["watermark"], 40);
    // The same size again is no re-creation (the emulator counts sessions).
    const auto sessions = (*status)["sessions"].get<int>();
    ASSERT_TRUE(source.setRefillLatency(std::chrono::milliseconds(40)));
    EXPECT_EQ((*emu_->status())["sessions"].get<int>(), sessions);
    // 0: the source's default, rate/25.
    ASSERT_TRUE(source.setRefillLatency(std::chrono::nanoseconds{0}));
    EXPECT_EQ(source.info().bufferSamples, 40u);
}

TEST_F(EmulatedDevice, BufferedOverrunIsCountedAndVisible) {
    // A reader that stalls longer than the kernel buffer lasts loses
    // samples; the source must say so (overrun, gap, lost count).
    auto source = openStarted(200);
    ASSERT_TRUE(source);
    Capture first = readSamples(*source, 20, 5);
    ASSERT_EQ(first.samples.size(), 20u);
    double bufferSeconds = double(source->info().kernelSamples) / source->info().rateHz;
    timespec stall{time_t(bufferSeconds) + 2, 0};
    nanosleep(&stall, nullptr);
    Capture after = readSamples(*source, 1000, 10);
    ASSERT_FALSE(after.error) << after.error->message;
    SourceStats st = source->stats();
    EXPECT_GE(st.overruns, 1u);
    EXPECT_GE(st.gaps, 1u);
    EXPECT_GT(st.lostSamples, 100u);
    EXPECT_EQ(st.backwardSteps, 0u);
    Result<nlohmann::json> status = emu_->status();
    ASSERT_TRUE(status);
    EXPECT_EQ((*status)["dropped"].get<uint64_t>(), st.lostSamples);
}

TEST_F(EmulatedDevice, BufferedReportsTheRateTheDriverChose) {
    auto source = openStarted(300);
    ASSERT_TRUE(source);
    EXPECT_DOUBLE_EQ(source->info().rateHz, 333); // 1000 / (divider + 1), divider = 2
    EXPECT_EQ(readFile(std::string(kDevDir) + "/sampling_frequency"), "333");
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    EXPECT_EQ(c.samples[1].timestampNs - c.samples[0].timestampNs, 3'000'000);
}

TEST_F(EmulatedDevice, BufferedMeasuresTheDeliveredRate) {
    // The driver says 333 Hz, the chip delivers 48/s: the timestamps tell,
    // and the source reports (and uses) what they say.
    ASSERT_TRUE(emu_->command("deliver 48"));
    auto source = openStarted(300);
    ASSERT_TRUE(source);
    EXPECT_DOUBLE_EQ(source->info().rateHz, 333); // what sampling_frequency says
    Capture c = readSamples(*source, 100, 10);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 100u);
    EXPECT_NEAR(source->info().rateHz, 48, 0.2);
    EXPECT_EQ(readFile(std::string(kDevDir) + "/sampling_frequency"), "333");
    // Counted against the measured period, nothing was lost.
    Capture more = readSamples(*source, 50, 5);
    ASSERT_FALSE(more.error) << more.error->message;
    EXPECT_EQ(source->stats().gaps, 0u);
    EXPECT_EQ(source->stats().lostSamples, 0u);

    // Delivering what it says again: the reported rate, exactly.
    ASSERT_TRUE(emu_->command("deliver off"));
    Capture back = readSamples(*source, 800, 10);
    ASSERT_FALSE(back.error) << back.error->message;
    EXPECT_DOUBLE_EQ(source->info().rateHz, 333);
}

TEST_F(EmulatedDevice, BufferedRateWithinToleranceIsTheReportedOne) {
    ASSERT_TRUE(emu_->command("deliver 48")); // 4 % off 50 Hz: the chip's oscillator
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    Capture c = readSamples(*source, 100, 10);
    ASSERT_FALSE(c.error) << c.error->message;
    EXPECT_DOUBLE_EQ(source->info().rateHz, 50);
}

TEST_F(EmulatedDevice, BufferedRefusesRatesOutsideTheDriversRange) {
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_TRUE(s) << s.error().message;
    Result<void> started = (*s)->start(2000);
    ASSERT_FALSE(started);
    EXPECT_EQ(started.error().code, -EINVAL);
    EXPECT_NE(started.error().message.find("4-1000 Hz"), std::string::npos);
}

TEST_F(EmulatedDevice, BufferedValuesFollowOrientation) {
    auto source = openStarted(100);
    ASSERT_TRUE(source);
    double scale = source->info().scale;
    EXPECT_DOUBLE_EQ(scale, 0.000598);
    for (std::array<double, 3> d :
         {std::array<double, 3>{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {0.5, 0.5, -0.7}}) {
        Result<int64_t> at = emu_->changeAt(fmt::format("orient {} {} {}", d[0], d[1], d[2]));
        ASSERT_TRUE(at) << at.error().message;
        Capture c = readSamples(*source, 150, 10);
        ASSERT_FALSE(c.error) << c.error->message;
        std::vector<Sample> after;
        for (const Sample& s : c.samples)
            if (s.timestampNs >= *at)
                after.push_back(s);
        ASSERT_GE(after.size(), 100u);
        std::array<double, 3> mean = meanCounts(after);
        std::array<double, 3> want = EmuControl::expectedCounts(truth_, d, scale);
        for (size_t i = 0; i < 3; ++i)
            EXPECT_NEAR(mean[i], want[i], 20)
                << "axis " << i << " direction " << d[0] << "," << d[1] << "," << d[2];
    }
}

TEST_F(EmulatedDevice, BufferedDeviceGoesAwayAndComesBack) {
    auto source = openStarted(100);
    ASSERT_TRUE(source);
    Capture before = readSamples(*source, 50, 5);
    ASSERT_FALSE(before.error) << before.error->message;
    ASSERT_EQ(before.samples.size(), 50u);

    ASSERT_TRUE(emu_->command("unplug"));
    Capture gone = readSamples(*source, 100000, 10);
    ASSERT_TRUE(gone.error) << "read() kept succeeding after the device left";
    EXPECT_EQ(gone.error->code, -ENODEV) << gone.error->message;
    EXPECT_NE(gone.error->message.find("went away"), std::string::npos) << gone.error->message;
    source.reset(); // destroying a source whose device is gone must be safe

    Result<std::unique_ptr<SampleSource>> missing = openIioSource({});
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, -ENODEV) << missing.error().message;

    ASSERT_TRUE(emu_->command("plug"));
    source = openStarted(100);
    ASSERT_TRUE(source);
    Capture after = readSamples(*source, 50, 5);
    ASSERT_FALSE(after.error) << after.error->message;
    EXPECT_EQ(after.samples.size(), 50u);
}

TEST_F(EmulatedDevice, BufferedScaleChangeIsPickedUp) {
    writeFile(std::string(kDevDir) + "/in_accel_scale", "0.002392");
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_DOUBLE_EQ(source->info().scale, 0.002392);
    Capture c = readSamples(*source, 50, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {0, 0, 1}, 0.002392);
    EXPECT_NEAR(meanCounts(c.samples)[2], want[2], 10);
    source->stop();

    // A value outside the driver's table is refused; the old one stays.
    writeFile(std::string(kDevDir) + "/in_accel_scale", "0.5");
    ASSERT_TRUE(source->start(50));
    EXPECT_DOUBLE_EQ(source->info().scale, 0.002392);
}

TEST_F(EmulatedDevice, BufferedLayoutComesFromTheScanElements) {
    // Only accel and temp, no timestamp: the source must still decode the
    // records (8 bytes each) and stamp them itself.
    ASSERT_TRUE(emu_->command("remove scan_elements/in_timestamp_en"));
    ASSERT_TRUE(emu_->command("remove scan_elements/in_timestamp_index"));
    ASSERT_TRUE(emu_->command("remove scan_elements/in_timestamp_type"));
    // The accelerometer's layout; the gyro's has tests of its own (iio_gyro_test.cpp).
    auto source = openStarted(50, kAccelOnly);
    ASSERT_TRUE(source);
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    Result<nlohmann::json> st = emu_->status();
    ASSERT_TRUE(st);
    EXPECT_EQ((*st)["record_bytes"].get<int>(), 8);
    EXPECT_NEAR(c.samples.back().temperatureC, 25, 0.01);
    for (size_t i = 1; i < c.samples.size(); ++i)
        EXPECT_GT(c.samples[i].timestampNs, c.samples[i - 1].timestampNs);
    EXPECT_EQ(source->stats().backwardSteps, 0u);
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {0, 0, 1}, 0.000598);
    EXPECT_NEAR(meanCounts(c.samples)[2], want[2], 25);
}

TEST_F(EmulatedDevice, BufferedSaturationIsDeliveredAsRails) {
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    Result<int64_t> at = emu_->changeAt("saturate");
    ASSERT_TRUE(at);
    Capture c = readSamples(*source, 30, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    size_t rails = 0;
    for (const Sample& s : c.samples)
        if (s.timestampNs >= *at)
            rails += s.counts[2] == INT16_MAX;
    EXPECT_GT(rails, 10u);
}

// ---- malformed trees: a clear error, no crash ------------------------------

TEST_F(EmulatedDevice, MalformedMissingScale) {
    ASSERT_TRUE(emu_->command("remove in_accel_scale"));
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("in_accel_scale"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().code, -ENODEV) << "a present device must not read as absent";
}

TEST_F(EmulatedDevice, MalformedGarbageScale) {
    ASSERT_TRUE(emu_->command("attr in_accel_scale garbage"));
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, -EINVAL);
    EXPECT_NE(s.error().message.find("Invalid in_accel_scale 'garbage'"), std::string::npos)
        << s.error().message;
}

TEST_F(EmulatedDevice, MalformedScaleOutsideTheDriversListIsRefused) {
    // A number, but no scale this driver has (in_accel_scale_available):
    // every reading would be garbage.  An error that says so, not -ENODEV.
    ASSERT_TRUE(emu_->command("attr in_accel_scale 1e308"));
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, -ERANGE);
    EXPECT_NE(s.error().message.find("in_accel_scale '1e308' is not one of the driver's scales "
                                     "(0.000598 0.001196 0.002392 0.004785)"),
              std::string::npos)
        << s.error().message;

    // Without the list, the family's widest range bounds it.
    ASSERT_TRUE(emu_->command("remove in_accel_scale_available"));
    s = openIioSource({});
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, -ERANGE) << s.error().message;
}

TEST_F(EmulatedDevice, MalformedGarbageFrequency) {
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_TRUE(s) << s.error().message;
    // A broken driver answers every write with junk.
    ASSERT_TRUE(emu_->command("attr sampling_frequency fast"));
    Result<void> started = (*s)->start(50);
    ASSERT_FALSE(started);
    EXPECT_NE(started.error().message.find("sampling_frequency"), std::string::npos)
        << started.error().message;
}

TEST_F(EmulatedDevice, MalformedScanType) {
    ASSERT_TRUE(emu_->command("attr scan_elements/in_accel_y_type le:u12/16>>4"));
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_TRUE(s) << s.error().message;
    Result<void> started = (*s)->start(50);
    ASSERT_FALSE(started);
    EXPECT_EQ(started.error().code, -ENOTSUP);
    EXPECT_NE(started.error().message.find("accel_y"), std::string::npos)
        << started.error().message;
}

TEST_F(EmulatedDevice, MalformedMissingChannel) {
    for (const char* f : {"in_accel_z_raw", "in_accel_z_calibbias", "scan_elements/in_accel_z_en",
                          "scan_elements/in_accel_z_index", "scan_elements/in_accel_z_type"})
        ASSERT_TRUE(emu_->command(std::string("remove ") + f));
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("accel_z"), std::string::npos) << s.error().message;
}

TEST_F(EmulatedDevice, MalformedMountMatrixIsOnlyAWarning) {
    ASSERT_TRUE(emu_->command("attr in_accel_mount_matrix 1, 0; zero"));
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
    EXPECT_EQ(source->info().mountMatrix, identity);
}

TEST_F(EmulatedDevice, BufferedSelectsTheDriversTrigger) {
    // Someone detached the trigger (a legal state): the source selects the
    // driver's own one again.
    writeFile(std::string(kDevDir) + "/trigger/current_trigger", "");
    ASSERT_EQ(readFile(std::string(kDevDir) + "/trigger/current_trigger"), "");
    EXPECT_FALSE(emu_->command("remove ../trigger0/name")); // the hook stays in the device
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_EQ(readFile(std::string(kDevDir) + "/trigger/current_trigger"), "mpu6050-dev0");
}

TEST_F(EmulatedDevice, DeviceSelection) {
    SourceConfig byId;
    byId.device = "iio:device0";
    Result<std::unique_ptr<SampleSource>> a = openIioSource(byId);
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ((*a)->info().device, "mpu6050");
    EXPECT_EQ((*a)->info().uri, "local:");

    SourceConfig other;
    other.device = "bmi160";
    Result<std::unique_ptr<SampleSource>> b = openIioSource(other);
    ASSERT_FALSE(b);
    EXPECT_EQ(b.error().code, -ENODEV);
    EXPECT_NE(b.error().message.find("bmi160"), std::string::npos);
}

// ---- the die temperature (issue 16) ------------------------------------------

TEST_F(EmulatedDevice, BufferedCarriesTheDieTemperatureInTheSameRecords) {
    ASSERT_TRUE(emu_->command("temperature set 40"));
    auto source = openStarted(50, kAccelOnly);
    ASSERT_TRUE(source);
    EXPECT_TRUE(source->info().temperature);
    Capture c = readSamples(*source, 50, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 50u);
    for (const Sample& s : c.samples)
        EXPECT_NEAR(s.temperatureC, 40, 0.01); // +-2 LSB of 1/340 degC
    // accel + temp + timestamp is 16 bytes, as accel + timestamp was: the
    // temperature fills the padding, so no record grows and no wake-up is added.
    Result<nlohmann::json> status = emu_->status();
    ASSERT_TRUE(status);
    EXPECT_EQ((*status)["record_bytes"].get<int>(), 16);
    const auto scan = (*status)["scan"].get<std::vector<std::string>>();
    EXPECT_EQ(scan, (std::vector<std::string>{"in_accel_x", "in_accel_y", "in_accel_z", "in_temp",
                                              "in_timestamp"}));
    EXPECT_LE(c.wakeups, 50u / source->info().bufferSamples + 3);

    Result<int64_t> change = emu_->changeAt("temperature set 30.5");
    ASSERT_TRUE(change);
    Capture later = readSamples(*source, 60, 5);
    ASSERT_FALSE(later.error) << later.error->message;
    ASSERT_FALSE(later.samples.empty());
    EXPECT_NEAR(later.samples.back().temperatureC, 30.5, 0.01);
}

TEST_F(EmulatedDevice, BufferedWithoutTemperatureChannelStreamsWithNaN) {
    for (const char* f :
         {"in_temp_raw", "in_temp_offset", "in_temp_scale", "scan_elements/in_temp_en",
          "scan_elements/in_temp_index", "scan_elements/in_temp_type"})
        ASSERT_TRUE(emu_->command(std::string("remove ") + f));
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().temperature);
    Capture c = readSamples(*source, 25, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 25u);
    for (const Sample& s : c.samples)
        EXPECT_TRUE(std::isnan(s.temperatureC));
}

TEST_F(EmulatedDevice, MalformedTemperatureScaleLeavesTheAccelerometerStreaming) {
    ASSERT_TRUE(emu_->command("attr in_temp_scale 1e308"));
    auto source = openStarted(50, kAccelOnly);
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().temperature);
    Capture c = readSamples(*source, 10, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 10u);
    EXPECT_TRUE(std::isnan(c.samples.back().temperatureC));
    Result<nlohmann::json> status = emu_->status();
    ASSERT_TRUE(status);
    const auto scan = (*status)["scan"].get<std::vector<std::string>>();
    EXPECT_EQ(scan,
              (std::vector<std::string>{"in_accel_x", "in_accel_y", "in_accel_z", "in_timestamp"}));
}

TEST_F(EmulatedDevice, PolledReadsTheTemperatureOncePerInterval) {
    ASSERT_TRUE(emu_->command("temperature set 35"));
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_TRUE(source->info().temperature);
    Capture c = readSamples(*source, 20, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 20u);
    for (const Sample& s : c.samples)
        EXPECT_NEAR(s.temperatureC, 35, 0.01);
    // A garbage in_temp_raw is no reason to stop the accelerometer: NaN.
    ASSERT_TRUE(emu_->command("attr in_temp_raw 12x"));
    Capture bad = readSamples(*source, 100, 5); // > IioPolledSource::kTemperatureIntervalNs
    ASSERT_FALSE(bad.error) << bad.error->message;
    ASSERT_EQ(bad.samples.size(), 100u);
    EXPECT_TRUE(std::isnan(bad.samples.back().temperatureC));
}

// ---- over the network: iiod serving the emulated device (with-iiod.sh) -------

TEST_F(EmulatedDevice, NetworkStreamsThroughIiod) {
    SourceConfig config;
    config.uri = "ip:127.0.0.1";
    auto source = openStarted(50, config);
    ASSERT_TRUE(source);
    EXPECT_EQ(source->info().uri, "ip:127.0.0.1");
    EXPECT_EQ(source->info().device, "mpu6050");
    EXPECT_TRUE(source->info().buffered);
    EXPECT_DOUBLE_EQ(source->info().scale, 0.000598);
    Capture c = readSamples(*source, 100, 10);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 100u);
    size_t bad = 0;
    for (size_t i = 1; i < c.samples.size(); ++i)
        bad += c.samples[i].timestampNs - c.samples[i - 1].timestampNs != 20'000'000;
    EXPECT_EQ(bad, 0u);
    EXPECT_LE(c.wakeups, 100u + 10u);
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {0, 0, 1}, 0.000598);
    EXPECT_NEAR(meanCounts(c.samples)[2], want[2], 15);
}

// ---- a device without a buffer (emulated-mpu6050 --no-buffer) ---------------

TEST_F(EmulatedDevice, PolledReadsRawAttributes) {
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_FALSE(source->info().buffered);
    EXPECT_TRUE(source->info().trigger.empty());
    Capture c = readSamples(*source, 50, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    ASSERT_EQ(c.samples.size(), 50u);
    for (size_t i = 1; i < c.samples.size(); ++i)
        EXPECT_GT(c.samples[i].timestampNs, c.samples[i - 1].timestampNs);
    ASSERT_TRUE(emu_->command("orient 1 0 0"));
    Capture x = readSamples(*source, 25, 5);
    ASSERT_FALSE(x.error) << x.error->message;
    std::array<double, 3> want = EmuControl::expectedCounts(truth_, {1, 0, 0}, 0.000598);
    EXPECT_NEAR(meanCounts(x.samples)[0], want[0], 60);
}

TEST_F(EmulatedDevice, PolledDeviceGoesAway) {
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    ASSERT_TRUE(emu_->command("unplug"));
    Capture c = readSamples(*source, 100000, 5);
    ASSERT_TRUE(c.error);
    EXPECT_EQ(c.error->code, -ENODEV) << c.error->message;
    ASSERT_TRUE(emu_->command("plug"));
    source = openStarted(50);
    ASSERT_TRUE(source);
}

TEST_F(EmulatedDevice, PolledGarbageRawIsAnError) {
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    ASSERT_TRUE(emu_->command("attr in_accel_x_raw 12x")); // pinned: no longer refreshed
    Capture c = readSamples(*source, 100000, 5);
    ASSERT_TRUE(c.error);
    EXPECT_EQ(c.error->code, -EINVAL);
    EXPECT_NE(c.error->message.find("in_accel_x_raw '12x'"), std::string::npos) << c.error->message;
}

TEST_F(EmulatedDevice, PolledOffsetRegistersAreTheCalibbiasAttributes) {
    Result<std::unique_ptr<SampleSource>> s = openIioSource({});
    ASSERT_TRUE(s) << s.error().message;
    SampleSource& source = **s;
    Result<std::array<int32_t, 3>> before = source.readOffsetRegisters();
    ASSERT_TRUE(before) << before.error().message;
    ASSERT_TRUE(source.writeOffsetRegisters({-2916, 1600, 0}));
    EXPECT_EQ(source.readOffsetRegisters(), (std::array<int32_t, 3>{-2916, 1600, 0}));
    // Never a value the register cannot hold.
    EXPECT_FALSE(source.writeOffsetRegisters({32768, 0, 0}));
    ASSERT_TRUE(emu_->command("attr in_accel_y_calibbias 12x"));
    Result<std::array<int32_t, 3>> garbage = source.readOffsetRegisters();
    ASSERT_FALSE(garbage);
    EXPECT_NE(garbage.error().message.find("in_accel_y_calibbias '12x'"), std::string::npos)
        << garbage.error().message;
}

// ---- another family member (emulated-mpu6050 --name icm20608) ---------------

TEST_F(EmulatedDevice, FamilyMemberIsFoundByDefault) {
    auto source = openStarted(50);
    ASSERT_TRUE(source);
    EXPECT_EQ(source->info().device, "icm20608");
    EXPECT_EQ(source->info().trigger, "icm20608-dev0");
    Capture c = readSamples(*source, 10, 5);
    ASSERT_FALSE(c.error) << c.error->message;
    EXPECT_EQ(c.samples.size(), 10u);
}

} // namespace
} // namespace accel
