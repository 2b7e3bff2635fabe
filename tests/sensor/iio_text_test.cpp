// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>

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

} // namespace
} // namespace accel
