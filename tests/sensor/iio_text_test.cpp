// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensor/iio_text.h"

namespace accel {
namespace {

TEST(IioText, ScaleParsesTheDriversValues) {
    for (auto [text, value] : {std::pair{"0.000598", 0.000598},
                               {"0.001196", 0.001196},
                               {"0.002392", 0.002392},
                               {"0.004785", 0.004785}}) {
        Result<double> r = parseIioScale(text);
        ASSERT_TRUE(r) << text;
        EXPECT_DOUBLE_EQ(*r, value);
    }
}

TEST(IioText, ScaleRejectsGarbage) {
    for (const char* text : {"", "garbage", "0", "-0.000598", "nan", "inf", "0.000598x", "1,5"}) {
        Result<double> r = parseIioScale(text);
        ASSERT_FALSE(r) << text;
        EXPECT_EQ(r.error().code, -EINVAL);
        EXPECT_NE(r.error().message.find("in_accel_scale"), std::string::npos);
    }
}

TEST(IioText, ScaleListParsesTheDriversTable) {
    Result<std::vector<double>> r = parseIioScaleList("0.000598 0.001196 0.002392 0.004785");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(*r, (std::vector<double>{0.000598, 0.001196, 0.002392, 0.004785}));
    EXPECT_TRUE(isListedScale(0.002392, *r));
    EXPECT_TRUE(isListedScale(0.0023920000001, *r));
    EXPECT_FALSE(isListedScale(1e308, *r));
    EXPECT_FALSE(isListedScale(0.0024, *r));
    EXPECT_FALSE(isListedScale(0.000598 * 2.5, *r));
}

TEST(IioText, ScaleListRejectsGarbageAndIsBounded) {
    for (const char* text : {"", "  ", "0.000598 x", "0.000598 -1", "nan", "0.1,0.2"})
        EXPECT_FALSE(parseIioScaleList(text)) << text;
    std::string many;
    for (int i = 0; i < 33; ++i)
        many += "0.001 ";
    EXPECT_FALSE(parseIioScaleList(many));
}

TEST(IioText, PrintableAttrEscapesAndBounds) {
    EXPECT_EQ(printableAttr("0.000598"), "0.000598");
    EXPECT_EQ(printableAttr("1\n<3>forged"), "1\\x0a<3>forged");
    EXPECT_EQ(printableAttr("a\\b"), "a\\x5cb");
    EXPECT_EQ(printableAttr(std::string(100, 'x')), std::string(64, 'x') + "...");
}

TEST(IioText, Frequency) {
    EXPECT_DOUBLE_EQ(*parseIioFrequency("333"), 333);
    EXPECT_FALSE(parseIioFrequency("fast"));
    EXPECT_FALSE(parseIioFrequency("0"));
}

TEST(IioText, MountMatrix) {
    Result<std::array<double, 9>> m = parseMountMatrix("1, 0, 0; 0, 1, 0; 0, 0, 1");
    ASSERT_TRUE(m);
    EXPECT_EQ(*m, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
    m = parseMountMatrix("0, -1, 0; 1, 0, 0; 0, 0, -1");
    ASSERT_TRUE(m);
    EXPECT_EQ(*m, (std::array<double, 9>{0, -1, 0, 1, 0, 0, 0, 0, -1}));
    m = parseMountMatrix("0.5, 0.866, 0; -0.866, 0.5, 0; 0, 0, 1");
    ASSERT_TRUE(m);
    EXPECT_DOUBLE_EQ((*m)[1], 0.866);
}

TEST(IioText, MountMatrixRejectsMalformed) {
    for (const char* text : {"", "1, 0, 0", "1, 0, 0; 0, 1, 0; 0, 0", "1, 0; 0, 1",
                             "1, 0, 0, 0; 1, 0; 0, 0, 1", "1, 0, 0; 0, 1, 0; 0, 0, 1; 1",
                             "a, 0, 0; 0, 1, 0; 0, 0, 1", "1; 0; 0; 0; 1; 0; 0; 0; 1"}) {
        EXPECT_FALSE(parseMountMatrix(text)) << text;
    }
}

TEST(IioText, DeviceNumber) {
    EXPECT_EQ(*iioDeviceNumber("iio:device0"), 0u);
    EXPECT_EQ(*iioDeviceNumber("iio:device12"), 12u);
    EXPECT_FALSE(iioDeviceNumber("trigger0"));
    EXPECT_FALSE(iioDeviceNumber("iio:device"));
    EXPECT_FALSE(iioDeviceNumber("iio:device-1"));
}

TEST(IioText, TemperatureConversionIsTheDrivers) {
    Result<double> offset = parseIioTemperatureOffset("12420");
    Result<double> scale = parseIioTemperatureScale("2.941176");
    ASSERT_TRUE(offset && scale);
    const TemperatureConversion conversion{*offset, *scale};
    // The datasheet: degC = raw / 340 + 36.53; raw -3920 is 25 degC.
    EXPECT_NEAR(conversion.celsius(-3920), 25.0, 1e-4);
    EXPECT_NEAR(conversion.celsius(0), 36.53, 1e-3);
    EXPECT_NEAR(conversion.celsius(3400), 46.53, 1e-3);
    EXPECT_TRUE(parseIioTemperatureOffset("-500.5"));
    EXPECT_EQ(TemperatureConversion{}.celsius(25000), 25.0); // no attributes: m degC
}

TEST(IioText, TemperatureConversionRejectsGarbage) {
    for (const char* bad : {"", "abc", "nan", "inf", "1e7", "12420x", "1,5"})
        EXPECT_FALSE(parseIioTemperatureOffset(bad)) << bad;
    for (const char* bad : {"", "0", "-2.9", "nan", "1e5", "2.9 K"})
        EXPECT_FALSE(parseIioTemperatureScale(bad)) << bad;
}

} // namespace
} // namespace accel
