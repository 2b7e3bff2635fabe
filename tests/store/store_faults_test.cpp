// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * A failed Save must leave the previous calibration intact: on a read-only
 * store directory and on a full disk.  Both are real here, not simulated:
 * a tmpfs remounted read-only (root ignores directory modes, so chmod would
 * prove nothing) and a 64 KiB tmpfs filled to the last page, each in a
 * private mount namespace.
 */
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <vector>

#include <fcntl.h>
#include <fmt/core.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "mount_namespace.h"
#include "store/calibration_store.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::sameRecord;
using test::sampleRecord;

std::vector<std::string> listDir(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

// "" when `path` holds exactly sampleRecord(); else what it holds.
std::string expectOldFile(const std::string& path) {
    auto loaded = loadCalibration(path);
    if (!loaded)
        return "old file no longer loads: " + loaded.error().message;
    if (!sameRecord(*loaded, sampleRecord()))
        return "old file was replaced";
    return {};
}

// "" when a save into a broken store (`where`) failed with `code` (its name
// `codeName`) and a message that says `says`; else what is wrong.
std::string refusedSave(const Result<void>& saved, const char* where, int code,
                        const char* codeName, const char* says) {
    if (saved)
        return fmt::format("save on {} succeeded", where);
    if (saved.error().code != code)
        return fmt::format("code {} instead of {}: {}", saved.error().code, codeName,
                           saved.error().message);
    if (saved.error().message.find(says) == std::string::npos)
        return "unclear message: " + saved.error().message;
    return "";
}

void runOrSkip(const std::function<std::string()>& check) {
    test::ChildResult result = test::runInMountNamespace(check);
    if (!result.started) {
        // As root (CI, the package build here) a namespace must work.
        ASSERT_NE(::getuid(), 0u) << result.message;
        GTEST_SKIP() << "no mount namespace for this user: " << result.message;
    }
    EXPECT_EQ(result.message, "");
}

TEST(StoreFaults, ReadOnlyDirectoryKeepsOldCalibration) {
    test::TempDir dir;
    ASSERT_FALSE(dir.path().empty());
    runOrSkip([&]() -> std::string {
        if (auto e = test::mountTmpfs(dir.path(), 1 << 20); !e.empty())
            return e;
        std::string path = dir.file("calibration.conf");
        if (auto saved = saveCalibration(path, sampleRecord()); !saved)
            return "first save failed: " + saved.error().message;
        if (auto e = test::remountReadOnly(dir.path()); !e.empty())
            return e;
        // Root writes anywhere but on a read-only mount: check it is one.
        if (int fd = ::open(dir.file("probe").c_str(), O_CREAT | O_WRONLY, 0600); fd >= 0) {
            ::close(fd);
            return "the read-only tmpfs is writable; the test proves nothing";
        }
        auto saved = saveCalibration(path, sampleRecord(0.001));
        if (auto e = refusedSave(saved, "a read-only directory", -EROFS, "-EROFS",
                                 "Read-only file system");
            !e.empty())
            return e;
        if (saved.error().message.find(dir.path()) == std::string::npos)
            return "unclear message: " + saved.error().message;
        return expectOldFile(path);
    });
}

TEST(StoreFaults, FullDiskKeepsOldCalibration) {
    test::TempDir dir;
    ASSERT_FALSE(dir.path().empty());
    runOrSkip([&]() -> std::string {
        if (auto e = test::mountTmpfs(dir.path(), 64 * 1024); !e.empty())
            return e;
        std::string path = dir.file("calibration.conf");
        if (auto saved = saveCalibration(path, sampleRecord()); !saved)
            return "first save failed: " + saved.error().message;
        // Fill every remaining page.
        int filler = ::open(dir.file("filler").c_str(), O_CREAT | O_WRONLY, 0600);
        if (filler < 0)
            return "cannot create the filler file";
        std::vector<char> block(4096, 'x');
        size_t total = 0;
        while (true) {
            ssize_t n = ::write(filler, block.data(), block.size());
            if (n <= 0)
                break;
            total += size_t(n);
        }
        int fillError = errno;
        ::close(filler);
        if (fillError != ENOSPC || total == 0)
            return fmt::format("filling the tmpfs stopped with {} after {} bytes",
                               std::strerror(fillError), total);

        if (auto e = refusedSave(saveCalibration(path, sampleRecord(0.001)), "a full disk", -ENOSPC,
                                 "-ENOSPC", "No space left on device");
            !e.empty())
            return e;
        if (auto e = expectOldFile(path); !e.empty())
            return e;
        // No half-written temporary left behind to fill the disk further.
        auto names = listDir(dir.path());
        if (names != std::vector<std::string>{"calibration.conf", "filler"})
            return fmt::format("left behind: {}", fmt::join(names, ", "));
        return {};
    });
}

} // namespace
} // namespace accel

// A skipped test has tested nothing: tell meson (exit 77) instead of passing.
int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    int result = RUN_ALL_TESTS();
    if (result == 0 && ::testing::UnitTest::GetInstance()->skipped_test_count() > 0)
        return 77;
    return result;
}
