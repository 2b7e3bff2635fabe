// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "bus/sensor_properties.h"
#include "property_signatures.h"

namespace accel {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SensorProperties, EachNameAndSignatureOnce) {
    std::set<std::string> names;
    for (const SensorProperty& p : sensorProperties()) {
        EXPECT_TRUE(names.insert(p.name).second) << p.name;
        const std::string signature = p.signature;
        EXPECT_TRUE(signature == "s" || signature == "d" || signature == "b" || signature == "u" ||
                    signature == "t" || signature == "ad")
            << p.name;
        EXPECT_EQ(findSensorProperty(p.name), &p);
    }
    EXPECT_EQ(names.size(), 30u);
    EXPECT_EQ(findSensorProperty("NoSuchProperty"), nullptr);
}

TEST(SensorProperties, ValuesHaveTheirSignaturesType) {
    const SensorState state;
    for (const SensorProperty& p : sensorProperties()) {
        EXPECT_EQ(p.read(state).index(), alternativeOf(p.signature)) << p.name;
    }
}

TEST(SensorProperties, ChangesAreThoseThatDiffer) {
    SensorState before;
    SensorState after = before;
    EXPECT_TRUE(changedSensorProperties(before, after).empty());
    after.status.state = DeviceState::Streaming;
    after.calibration.matrix[4] = 1.01;
    after.drift.stillPeriods = 3;
    const auto changed = changedSensorProperties(before, after);
    ASSERT_EQ(changed.size(), 3u);
    EXPECT_STREQ(changed[0], "State");
    EXPECT_STREQ(changed[1], "Matrix");
    EXPECT_STREQ(changed[2], "DriftStillPeriods");
}

TEST(SensorProperties, StillUnknownIsNoChange) {
    SensorState before;
    before.drift.driftMg = kNaN;
    before.calibration.temperatureC = kNaN;
    SensorState after = before;
    EXPECT_TRUE(changedSensorProperties(before, after).empty());
    after.drift.driftMg = 0.4;
    const auto changed = changedSensorProperties(before, after);
    ASSERT_EQ(changed.size(), 1u);
    EXPECT_STREQ(changed[0], "Drift");
    EXPECT_EQ(changedSensorProperties(after, before).size(), 1u);
}

// The gyro's bias estimate is NaN NaN NaN until a rest: still unknown is no
// change, and each of its parts is its own property.
TEST(SensorProperties, GyroBiasEstimateIsAnnouncedWhenARestEnds) {
    SensorState before;
    SensorState after = before;
    EXPECT_TRUE(changedSensorProperties(before, after).empty());
    after.gyroBias.estimate = {0.03, -0.05, 0.014};
    after.gyroBias.estimateRests = 1;
    auto changed = changedSensorProperties(before, after);
    ASSERT_EQ(changed.size(), 2u);
    EXPECT_STREQ(changed[0], "GyroBiasEstimate");
    EXPECT_STREQ(changed[1], "GyroBiasEstimateRests");
    before = after;
    after.gyroBias.bias = after.gyroBias.estimate;
    after.gyroBias.source = "estimate";
    changed = changedSensorProperties(before, after);
    ASSERT_EQ(changed.size(), 2u);
    EXPECT_STREQ(changed[0], "GyroBias");
    EXPECT_STREQ(changed[1], "GyroBiasSource");
    const auto* p = findSensorProperty("GyroBias");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(std::get<std::span<const double>>(p->read(after)).size(), 3u);
}

// A CalibrationError quotes the file it could not load: whatever a writer
// of that file put there comes out unable to drive a terminal, and as
// UTF-8 that D-Bus accepts.
TEST(SensorProperties, TextFromFilesIsSafeOnTheBus) {
    SensorState state;
    state.calibration.error = "line 3: bad value '\x1b]0;owned\x07\x1b[2J' \xff\xfe end";
    const auto* p = findSensorProperty("CalibrationError");
    ASSERT_NE(p, nullptr);
    const std::string shown = std::get<std::string>(p->read(state));
    EXPECT_EQ(shown.find('\x1b'), std::string::npos) << shown;
    EXPECT_EQ(shown.find('\x07'), std::string::npos) << shown;
    EXPECT_NE(shown.find("\\x1b"), std::string::npos) << shown;
    EXPECT_NE(shown.find("\xef\xbf\xbd\xef\xbf\xbd end"), std::string::npos) << shown;
    EXPECT_EQ(busSafeText("Grüße, 25 °C"), "Grüße, 25 °C");                         // UTF-8 kept
    EXPECT_EQ(busSafeText("\xc0\xaf"), "\xef\xbf\xbd\xef\xbf\xbd");                 // overlong '/'
    EXPECT_EQ(busSafeText("\xed\xa0\x80"), "\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd"); // surrogate
    EXPECT_EQ(busSafeText("\xe2\x82"), "\xef\xbf\xbd\xef\xbf\xbd");                 // cut short
}

} // namespace
} // namespace accel
