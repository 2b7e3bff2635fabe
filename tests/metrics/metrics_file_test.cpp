// SPDX-License-Identifier: LGPL-2.1-or-later
// The metrics file in real directories: atomic replacement, and the
// directories an unprivileged user could offer instead (attacks).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "metrics/metrics_file.h"
#include "metrics_test_support.h"

namespace accel {
namespace {

namespace fs = std::filesystem;

using MetricsFile = test::MetricsDirTest;
using test::readFile;

TEST_F(MetricsFile, ReplacesTheFileWholeAndLeavesNothingElse) {
    ASSERT_TRUE(writeMetricsFile(root_, "accelcal_calibrated 0\n"));
    auto second = writeMetricsFile(root_, "accelcal_calibrated 1\n");
    ASSERT_TRUE(second) << second.error().message;
    EXPECT_EQ(readFile(root_ / "accelcal.prom"), "accelcal_calibrated 1\n");
    size_t entries = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(root_))
        ++entries;
    EXPECT_EQ(entries, 1u) << "no temporary file left behind";
    struct stat st {};
    ASSERT_EQ(stat((root_ / "accelcal.prom").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0644u) << "readable by the collector's user";

    ASSERT_TRUE(removeMetricsFile(root_));
    EXPECT_FALSE(fs::exists(root_ / "accelcal.prom"));
    EXPECT_TRUE(removeMetricsFile(root_)) << "absent is fine";
}

TEST_F(MetricsFile, ASymbolicLinkIsRefused) {
    fs::create_directory(root_ / "real");
    fs::create_directory_symlink(root_ / "real", root_ / "link");
    auto written = writeMetricsFile(root_ / "link", "x 1\n");
    ASSERT_FALSE(written);
    EXPECT_NE(written.error().message.find("is a symbolic link"), std::string::npos)
        << written.error().message;
    EXPECT_FALSE(fs::exists(root_ / "real" / "accelcal.prom"));
}

TEST_F(MetricsFile, APlantedLinkAtTheTemporaryNameIsNotFollowed) {
    // Someone who could write the directory plants the temporary name as a
    // link to a file of accelcald's; the write replaces the link, never
    // writes through it.
    const fs::path victim = root_ / "victim";
    std::ofstream(victim) << "keep\n";
    fs::create_directory(root_ / "dir");
    fs::create_symlink(victim,
                       root_ / "dir" / (".accelcal.prom." + std::to_string(getpid()) + ".tmp"));
    ASSERT_TRUE(writeMetricsFile(root_ / "dir", "x 1\n"));
    EXPECT_EQ(readFile(victim), "keep\n");
    EXPECT_EQ(readFile(root_ / "dir" / "accelcal.prom"), "x 1\n");
}

TEST_F(MetricsFile, NotADirectoryOrMissingSaysSo) {
    std::ofstream(root_ / "file") << "";
    auto file = writeMetricsFile(root_ / "file", "x 1\n");
    ASSERT_FALSE(file);
    EXPECT_NE(file.error().message.find("is not a directory"), std::string::npos)
        << file.error().message;
    auto missing = writeMetricsFile(root_ / "missing", "x 1\n");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("No such file or directory"), std::string::npos)
        << missing.error().message;
}

TEST_F(MetricsFile, AWorldWritableDirectoryIsRefusedUnlessSticky) {
    const fs::path shared = root_ / "shared";
    fs::create_directory(shared);
    ASSERT_EQ(chmod(shared.c_str(), 0777), 0);
    auto open = writeMetricsFile(shared, "x 1\n");
    ASSERT_FALSE(open);
    EXPECT_NE(open.error().message.find("writable by every user"), std::string::npos)
        << open.error().message;
    ASSERT_EQ(chmod(shared.c_str(), 01777), 0); // sticky, like /tmp: others cannot replace it
    EXPECT_TRUE(writeMetricsFile(shared, "x 1\n"));

    // Another user's directory: tests/metrics/test_node_exporter.py (as root).
}

} // namespace
} // namespace accel
