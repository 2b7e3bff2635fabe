// SPDX-License-Identifier: LGPL-2.1-or-later
// The terminal chart of check, fit and thermal: within 80 columns, bars in
// proportion, plain ASCII when the locale is not UTF-8.
#include <cstdlib>

#include <gtest/gtest.h>

#include "views/error_chart.h"

namespace accel::cli {
namespace {

// Columns of a line of ASCII and the chart's block characters (3 bytes each).
size_t columns(const std::string& line) {
    size_t n = 0;
    for (unsigned char c : line)
        if ((c & 0xc0) != 0x80)
            ++n;
    return n;
}

const std::vector<ChartBar> kBars = {{"1 E-H-S", 0.5},
                                     {"2 a label far too long for its column", -1.0},
                                     {"3", 0},
                                     {"4\x1b[2J", 0.26}};

TEST(ErrorChart, UnicodeBarsFitIn80ColumnsInProportion) {
    const auto lines = errorChartLines("|a| - g per pose", kBars, true);
    ASSERT_EQ(lines.size(), kBars.size() + 1);
    for (const std::string& line : lines)
        EXPECT_LE(columns(line), 80u) << line;
    auto blocks = [](const std::string& line) {
        size_t n = 0;
        for (size_t pos = line.find("█"); pos != std::string::npos; pos = line.find("█", pos + 1))
            ++n;
        return n;
    };
    EXPECT_EQ(blocks(lines[2]), 50u) << "the largest fills the bar: " << lines[2];
    EXPECT_EQ(blocks(lines[1]), 25u) << lines[1];
    EXPECT_EQ(blocks(lines[3]), 0u);
    EXPECT_NE(lines[2].find("-1.000 mg"), std::string::npos);
    EXPECT_NE(lines[2].find("2 a label far~"), std::string::npos);
    EXPECT_EQ(lines[4].find('\x1b'), std::string::npos) << "labels from files are escaped";
}

TEST(ErrorChart, AsciiWithoutUtf8) {
    const auto lines = errorChartLines("t", kBars, false);
    for (const std::string& line : lines) {
        EXPECT_LE(line.size(), 80u);
        for (unsigned char c : line)
            EXPECT_LT(c, 0x80) << line;
    }
    EXPECT_NE(lines[2].find(std::string(50, '#')), std::string::npos) << lines[2];
    EXPECT_TRUE(errorChartLines("t", {}, true).empty());
}

TEST(ErrorChart, LocaleFromTheUsualVariables) {
    setenv("LC_ALL", "", 1);
    setenv("LC_CTYPE", "C", 1);
    setenv("LANG", "en_GB.UTF-8", 1);
    EXPECT_FALSE(localeIsUtf8()) << "LC_CTYPE wins over LANG";
    unsetenv("LC_CTYPE");
    EXPECT_TRUE(localeIsUtf8());
    setenv("LC_ALL", "de_DE.utf8", 1);
    setenv("LANG", "C", 1);
    EXPECT_TRUE(localeIsUtf8());
}

} // namespace
} // namespace accel::cli
