// SPDX-License-Identifier: LGPL-2.1-or-later
// The start count in a real directory: counted up from nothing, a file that
// holds no count counted from again, a directory that is a link refused.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "metrics/start_count.h"
#include "metrics_test_support.h"

namespace accel {
namespace {

namespace fs = std::filesystem;

class StartCountDir : public test::MetricsDirTest {
protected:
    std::string countFile() const { return test::readFile(root_ / "starts"); }
    void plant(const std::string& text) const { std::ofstream(root_ / "starts") << text; }
};

TEST_F(StartCountDir, CountsEachStartFromTheFirstSinceBoot) {
    for (uint64_t n = 1; n <= 3; ++n) {
        Result<StartCount> count = countStart(root_);
        ASSERT_TRUE(count) << count.error().message;
        EXPECT_EQ(count->starts, n);
        EXPECT_EQ(count->problem, "");
        EXPECT_EQ(countFile(), std::to_string(n) + "\n");
    }
    EXPECT_EQ(fs::status(root_ / "starts").permissions(),
              fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                  fs::perms::others_read);
    size_t files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(root_))
        ++files;
    EXPECT_EQ(files, 1u) << "no temporary file left";
}

TEST_F(StartCountDir, AFileWithoutACountIsCountedFromAgainAndSaysSo) {
    for (const std::string junk : {"junk\n", "-4\n", "1 2\n", "", "99999999999999999999999\n"}) {
        plant(junk);
        Result<StartCount> count = countStart(root_);
        ASSERT_TRUE(count) << count.error().message;
        EXPECT_EQ(count->starts, 1u) << junk;
        EXPECT_NE(count->problem.find("holds no count"), std::string::npos) << count->problem;
        EXPECT_EQ(countFile(), "1\n");
    }
    plant(std::string(100'000, '7')); // larger than any count: not read
    Result<StartCount> big = countStart(root_);
    ASSERT_TRUE(big) << big.error().message;
    EXPECT_EQ(big->starts, 1u);
    EXPECT_NE(big->problem, "");
}

TEST_F(StartCountDir, ASymbolicLinkedDirectoryIsRefused) {
    const fs::path target = root_ / "target", link = root_ / "link";
    fs::create_directory(target);
    fs::create_directory_symlink(target, link);
    Result<StartCount> count = countStart(link);
    ASSERT_FALSE(count);
    EXPECT_NE(count.error().message.find("symbolic link"), std::string::npos);
    EXPECT_TRUE(fs::is_empty(target));
}

TEST(StartCount, ParsesOneDecimalNumberOf64Bits) {
    uint64_t n = 42;
    EXPECT_TRUE(parseStartCount("7\n", n));
    EXPECT_EQ(n, 7u);
    EXPECT_TRUE(parseStartCount("18446744073709551615", n));
    EXPECT_EQ(n, std::numeric_limits<uint64_t>::max());
    n = 42;
    for (const char* bad : {"18446744073709551616", "", "\n", "7\n\n", " 7", "0x10", "+1"})
        EXPECT_FALSE(parseStartCount(bad, n)) << bad;
    EXPECT_EQ(n, 42u);
}

TEST(StartCount, TheRuntimeDirectoryIsSystemdsFirstAbsoluteEntry) {
    ASSERT_EQ(setenv("RUNTIME_DIRECTORY", "/run/accelcal:/run/other", 1), 0);
    EXPECT_EQ(runtimeDirectory(), "/run/accelcal");
    ASSERT_EQ(setenv("RUNTIME_DIRECTORY", "relative", 1), 0);
    EXPECT_EQ(runtimeDirectory(), "");
    ASSERT_EQ(unsetenv("RUNTIME_DIRECTORY"), 0);
    EXPECT_EQ(runtimeDirectory(), "");
}

} // namespace
} // namespace accel
