// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stream/line_reader.h"

namespace accel::stream {
namespace {

struct Collected {
    std::vector<std::string> lines;
    int overlong = 0;
};

void feed(LineReader& reader, std::string_view bytes, Collected& out) {
    reader.feed(
        bytes, [&](std::string_view line) { out.lines.emplace_back(line); },
        [&] { ++out.overlong; });
}

TEST(LineReader, SplitsLinesAcrossReads) {
    LineReader reader(16);
    Collected out;
    feed(reader, "ab\ncd", out);
    feed(reader, "e\n\nf", out);
    EXPECT_EQ(out.lines, (std::vector<std::string>{"ab", "cde", ""}));
    EXPECT_EQ(reader.buffered(), 1u);
}

TEST(LineReader, ReportsAnOverlongLineOnceAndResumesAfterIt) {
    LineReader reader(8);
    Collected out;
    feed(reader, "12345", out);
    feed(reader, "6789", out); // 9 bytes, no newline yet
    feed(reader, std::string(100000, 'x'), out);
    EXPECT_LE(reader.buffered(), 8u);
    feed(reader, "yy\nok\n", out);
    EXPECT_EQ(out.overlong, 1);
    EXPECT_EQ(out.lines, (std::vector<std::string>{"ok"}));
}

TEST(LineReader, OverlongLineInOneRead) {
    LineReader reader(4);
    Collected out;
    feed(reader, "12345\n1234\n", out);
    EXPECT_EQ(out.overlong, 1);
    EXPECT_EQ(out.lines, (std::vector<std::string>{"1234"}));
}

} // namespace
} // namespace accel::stream
