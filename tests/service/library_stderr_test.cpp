// SPDX-License-Identifier: LGPL-2.1-or-later
// The stream libiio prints through: every line gets a syslog priority.
#include <string>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "service/library_stderr.h"

namespace accel {
namespace {

// Writes through a prioritizing stream into a pipe and returns what came out.
template <typename Body>
std::string through(Body&& body) {
    int p[2];
    EXPECT_EQ(pipe2(p, O_CLOEXEC | O_NONBLOCK), 0);
    FILE* stream = openPrioritizingStream(p[1]);
    EXPECT_NE(stream, nullptr);
    body(stream);
    fclose(stream);
    close(p[1]);
    std::string out;
    char buf[8192];
    ssize_t n;
    while ((n = read(p[0], buf, sizeof(buf))) > 0)
        out.append(buf, size_t(n));
    close(p[0]);
    return out;
}

TEST(LibraryStderr, LibiiosLinesGetTheirPriority) {
    const std::string out = through([](FILE* f) {
        fprintf(f, "WARNING: High-speed mode not enabled\n");
        fprintf(f, "ERROR: Error during channel[%u] disable: %s\n", 3u, "Device or resource busy");
        fprintf(f, "DEBUG: something\n");
        fprintf(f, "no word at all\n");
    });
    EXPECT_EQ(out, "<4>WARNING: High-speed mode not enabled\n"
                   "<3>ERROR: Error during channel[3] disable: Device or resource busy\n"
                   "<7>DEBUG: something\n"
                   "<4>no word at all\n");
}

TEST(LibraryStderr, PartialWritesMakeOneLineAndPrefixedLinesStay) {
    const std::string out = through([](FILE* f) {
        fputs("ERR", f);
        fputs("OR: split ", f);
        fputs("line\n<6>already prefixed\nlast without newline", f);
    });
    EXPECT_EQ(out, "<3>ERROR: split line\n<6>already prefixed\n<4>last without newline\n");
}

TEST(LibraryStderr, LongLinesAreSplitNotHeld) {
    const std::string out = through([](FILE* f) { fputs(std::string(5000, 'x').c_str(), f); });
    EXPECT_EQ(out, "<4>" + std::string(4096, 'x') + "\n<4>" + std::string(904, 'x') + "\n");
}

TEST(LibraryStderr, Classification) {
    EXPECT_EQ(libraryLinePriority("ERROR: x"), 3);
    EXPECT_EQ(libraryLinePriority("WARNING: x"), 4);
    EXPECT_EQ(libraryLinePriority("INFO: x"), 6);
    EXPECT_EQ(libraryLinePriority("DEBUG: x"), 7);
    EXPECT_EQ(libraryLinePriority("error lower case"), 4);
    EXPECT_EQ(libraryLinePriority(""), 4);
}

} // namespace
} // namespace accel
