// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Crash consistency of saveCalibration(): a child saves new calibrations in a
 * loop and is killed with SIGKILL at a random moment, again and again.  After
 * every kill the store must hold one complete, valid calibration, and never
 * an older one than was there before the kill.
 *
 * ACCELCAL_CRASH_ITERATIONS sets the number of kills (default 200, the CI
 * figure; docs/reliability.md records a longer run).
 */
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <fcntl.h>
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "store/calibration_store.h"
#include "store_test_support.h"

namespace accel {
namespace {

// Record number `seq`: distinct numbers in S and O, and the number itself
// as a metric, so a torn mixture of two records cannot pass as either.
CalibrationRecord numbered(int64_t seq) {
    CalibrationRecord r = test::sampleRecord(double(seq % 1000) * 1e-6);
    r.metrics["seq"] = double(seq);
    r.id = fmt::format("{:032x}", seq);
    return r;
}

// Saves forever, writing a byte to `progressFd` after each completed save.
[[noreturn]] void saveForever(const std::string& path, int64_t firstSeq, int progressFd) {
    for (int64_t seq = firstSeq;; ++seq) {
        if (!saveCalibration(path, numbered(seq)))
            ::_exit(1);
        (void)!::write(progressFd, "s", 1);
    }
}

// Mean time of one save here, to aim the kills inside saves.
double meanSaveUs(const std::string& path) {
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 10; ++i)
        (void)saveCalibration(path, numbered(0));
    auto elapsed = std::chrono::steady_clock::now() - start;
    return std::chrono::duration<double, std::micro>(elapsed).count() / 10;
}

int iterations() {
    const char* env = std::getenv("ACCELCAL_CRASH_ITERATIONS");
    return env ? std::max(1, std::atoi(env)) : 200;
}

TEST(CrashConsistency, KilledSaveLeavesOldOrNewCalibration) {
    test::TempDir dir;
    ASSERT_FALSE(dir.path().empty());
    const std::string path = dir.file("calibration.conf");
    ASSERT_TRUE(saveCalibration(path, numbered(0)));

    // After the child's first completed save the kill lands at a random
    // point of the saves that follow, which take about `saveUs` each.
    const double saveUs = meanSaveUs(path);
    std::mt19937 random(std::random_device{}());
    std::uniform_real_distribution<double> delayUs(0, 2 * saveUs);
    int64_t lastSeq = 0;
    int leftovers = 0;
    const int count = iterations();
    for (int i = 0; i < count; ++i) {
        int progress[2];
        ASSERT_EQ(::pipe2(progress, O_CLOEXEC), 0);
        pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::fcntl(progress[1], F_SETFL, O_NONBLOCK);
            saveForever(path, lastSeq + 1, progress[1]);
        }
        ::close(progress[1]);
        char byte;
        ASSERT_EQ(::read(progress[0], &byte, 1), 1) << "the saving child failed";
        ::usleep(useconds_t(delayUs(random)));
        ::kill(child, SIGKILL);
        ::close(progress[0]);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFSIGNALED(status)) << "the saving child stopped by itself: a save failed";

        auto loaded = loadCalibration(path);
        ASSERT_TRUE(loaded) << "iteration " << i << ": " << loaded.error().message;
        auto seq = int64_t(loaded->metrics["seq"]);
        ASSERT_TRUE(test::sameRecord(*loaded, numbered(seq)))
            << "iteration " << i << ": the file mixes records";
        // The child finished at least one save: the file can only be newer.
        ASSERT_GT(seq, lastSeq) << "iteration " << i << ": an older calibration came back";
        lastSeq = seq;

        // A kill between link and rename leaves a hidden temporary; nothing
        // else may appear.
        for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
            std::string name = entry.path().filename();
            if (name == "calibration.conf")
                continue;
            ASSERT_TRUE(name.starts_with(".calibration.conf.")) << name;
            std::filesystem::remove(entry.path());
            ++leftovers;
        }
    }
    RecordProperty("iterations", count);
    RecordProperty("leftover_temporaries", leftovers);
    std::printf("%d kills (saves take %.0f us), %d left a temporary file\n", count, saveUs,
                leftovers);
}

} // namespace
} // namespace accel
