// SPDX-License-Identifier: LGPL-2.1-or-later
#include <fstream>
#include <string>

#include <fcntl.h>
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "store/calibration_history.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;
using test::TempDir;

CalibrationRecord recordNumber(int n) {
    CalibrationRecord r = sampleRecord(1e-4 * n);
    r.id = fmt::format("{:032x}", 0xabc000 + n);
    r.createdAtUs += int64_t(n) * 1'000'000;
    return r;
}

bool contains(const std::vector<std::string>& problems, const std::string& text) {
    for (const std::string& p : problems)
        if (p.find(text) != std::string::npos)
            return true;
    return false;
}

TEST(CalibrationHistory, KeepsTheNewestUpToTheLimitNewestFirst) {
    TempDir dir;
    for (int n = 1; n <= 5; ++n)
        ASSERT_TRUE(addToHistory(dir.path(), recordNumber(n), 3, recordNumber(n).id));
    HistoryListing listing = listHistory(dir.path());
    EXPECT_TRUE(listing.problems.empty());
    ASSERT_EQ(listing.entries.size(), 3u);
    EXPECT_TRUE(sameRecord(listing.entries[0].record, recordNumber(5)));
    EXPECT_TRUE(sameRecord(listing.entries[2].record, recordNumber(3)));
    EXPECT_EQ(listing.entries[0].file, "history." + recordNumber(5).id + ".conf");
}

TEST(CalibrationHistory, TheCalibrationInUseIsNeverPruned) {
    TempDir dir;
    for (int n = 1; n <= 4; ++n)
        ASSERT_TRUE(addToHistory(dir.path(), recordNumber(n), 2, recordNumber(1).id));
    HistoryListing listing = listHistory(dir.path());
    ASSERT_EQ(listing.entries.size(), 2u);
    EXPECT_EQ(listing.entries[0].record.id, recordNumber(4).id);
    EXPECT_EQ(listing.entries[1].record.id, recordNumber(1).id);
}

TEST(CalibrationHistory, AddingTwiceKeepsOneFile) {
    TempDir dir;
    ASSERT_TRUE(addToHistory(dir.path(), recordNumber(1), 10, ""));
    ASSERT_TRUE(addToHistory(dir.path(), recordNumber(1), 10, ""));
    EXPECT_EQ(listHistory(dir.path()).entries.size(), 1u);
}

TEST(CalibrationHistory, FindsByIdOrAUniquePrefix) {
    TempDir dir;
    CalibrationRecord a = recordNumber(1), b = recordNumber(2);
    a.id = "aaaa1111";
    b.id = "aaaa2222";
    ASSERT_TRUE(addToHistory(dir.path(), a, 10, ""));
    ASSERT_TRUE(addToHistory(dir.path(), b, 10, ""));
    HistoryListing listing = listHistory(dir.path());
    EXPECT_EQ(findHistory(listing, "aaaa2222")->id, "aaaa2222");
    EXPECT_EQ(findHistory(listing, "aaaa1")->id, "aaaa1111");
    auto ambiguous = findHistory(listing, "aaaa");
    ASSERT_FALSE(ambiguous);
    EXPECT_EQ(ambiguous.error().kind, ErrorKind::InvalidArgs);
    EXPECT_NE(ambiguous.error().message.find("more than one"), std::string::npos);
    auto missing = findHistory(listing, "bbbb");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("No calibration 'bbbb' in the history"),
              std::string::npos);
    // Too short to be a prefix: only an exact id.
    EXPECT_FALSE(findHistory(listing, "aaa"));
}

TEST(CalibrationHistory, AnIdThatIsNoFileNameGetsAHashedName) {
    CalibrationRecord r = recordNumber(1);
    r.id = "../../etc/passwd";
    const std::string name = historyFileName(r);
    EXPECT_EQ(name.find('/'), std::string::npos);
    EXPECT_TRUE(name.starts_with("history.x")) << name;
    TempDir dir;
    ASSERT_TRUE(addToHistory(dir.path(), r, 10, ""));
    EXPECT_EQ(findHistory(listHistory(dir.path()), "../../etc/passwd")->id, r.id);
}

// Every kind of file that is not a calibration is reported by name and
// skipped; the good entries are still listed, and nothing blocks.
TEST(CalibrationHistory, HostileFilesAreReportedAndSkipped) {
    TempDir dir;
    ASSERT_TRUE(addToHistory(dir.path(), recordNumber(1), 10, ""));
    ASSERT_EQ(::symlink("/etc/passwd", dir.file("history.link.conf").c_str()), 0);
    ASSERT_EQ(::mkfifo(dir.file("history.fifo.conf").c_str(), 0644), 0);
    {
        std::ofstream(dir.file("history.garbage.conf")) << "\x01\x02 not a calibration\n";
        std::ofstream huge(dir.file("history.huge.conf"));
        huge << std::string(200 * 1024, '#');
    }
    ASSERT_EQ(::mkdir(dir.file("history.dir.conf").c_str(), 0755), 0);

    HistoryListing listing = listHistory(dir.path());
    ASSERT_EQ(listing.entries.size(), 1u);
    EXPECT_EQ(listing.entries[0].record.id, recordNumber(1).id);
    ASSERT_EQ(listing.problems.size(), 5u);
    EXPECT_TRUE(contains(listing.problems, "history.link.conf: a symbolic link (not followed)"));
    EXPECT_TRUE(contains(listing.problems, "history.fifo.conf: a FIFO, not a regular file"));
    EXPECT_TRUE(contains(listing.problems, "history.huge.conf: 204800 bytes, larger than"));
    EXPECT_TRUE(contains(listing.problems, "history.dir.conf: a directory, not a regular file"));
    EXPECT_TRUE(contains(listing.problems, "history.garbage.conf"));

    // Pruning removes only entries that read as calibrations.
    for (int n = 2; n <= 4; ++n)
        ASSERT_TRUE(addToHistory(dir.path(), recordNumber(n), 1, ""));
    struct stat st {};
    EXPECT_EQ(::lstat(dir.file("history.link.conf").c_str(), &st), 0);
    EXPECT_EQ(::lstat(dir.file("history.fifo.conf").c_str(), &st), 0);
    EXPECT_EQ(::lstat(dir.file("history.garbage.conf").c_str(), &st), 0);
    EXPECT_EQ(listHistory(dir.path()).entries.size(), 1u);
}

TEST(CalibrationHistory, AMissingDirectoryIsAnEmptyHistory) {
    HistoryListing listing = listHistory("/nonexistent/accelcal");
    EXPECT_TRUE(listing.entries.empty());
    EXPECT_TRUE(listing.problems.empty());
}

} // namespace
} // namespace accel
