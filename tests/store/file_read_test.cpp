// SPDX-License-Identifier: LGPL-2.1-or-later
// base/file_read.h: how the store, the daemon's configuration and
// calib-wizard's thermal recording are read (the store's own tests cover
// the messages as its callers see them).
#include <string>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "base/file_read.h"
#include "store_test_support.h"

namespace accel {
namespace {

using test::TempDir;

void writeText(const std::string& path, const std::string& text) {
    UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    ASSERT_TRUE(fd);
    ASSERT_EQ(::write(fd.get(), text.data(), text.size()), ssize_t(text.size()));
}

std::string openError(const std::string& path, int flags) {
    auto fd = openRegularFile(path, flags);
    return fd ? std::string() : fd.error().message;
}

TEST(FileRead, RefusesWhatIsNotARegularFileNamingIt) {
    TempDir dir;
    ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
    ASSERT_EQ(::symlink("/etc/passwd", dir.file("link").c_str()), 0);
    ASSERT_EQ(::mkdir(dir.file("dir").c_str(), 0755), 0);
    UniqueFd listener(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    const std::string socketPath = dir.file("sock");
    ASSERT_LT(socketPath.size(), sizeof(address.sun_path));
    socketPath.copy(address.sun_path, socketPath.size());
    ASSERT_EQ(::bind(listener.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);

    // A FIFO with no writer: the open returns at once (it would block
    // without O_NONBLOCK), and is refused.
    EXPECT_EQ(openError(dir.file("fifo"), O_RDONLY),
              "Failed to read " + dir.file("fifo") + ": a FIFO, not a regular file");
    EXPECT_EQ(openError(dir.file("fifo"), O_RDWR),
              "Failed to read " + dir.file("fifo") + ": a FIFO, not a regular file");
    EXPECT_EQ(openError(dir.file("link"), O_RDONLY),
              "Failed to open " + dir.file("link") + ": a symbolic link (not followed)");
    EXPECT_EQ(openError(dir.file("dir"), O_RDONLY),
              "Failed to read " + dir.file("dir") + ": a directory, not a regular file");
    EXPECT_EQ(openError("/dev/null", O_RDWR),
              "Failed to read /dev/null: a character device, not a regular file");
    // A socket cannot be opened at all: the open's own error.
    EXPECT_EQ(openError(socketPath, O_RDONLY),
              "Failed to open " + socketPath + ": No such device or address");
    auto missing = openRegularFile(dir.file("missing"), O_RDONLY);
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, -ENOENT);
}

TEST(FileRead, GivesABlockingCloseOnExecDescriptorOfARegularFile) {
    TempDir dir;
    writeText(dir.file("recording"), "line 1\nline 2\n");
    auto fd = openRegularFile(dir.file("recording"), O_RDWR);
    ASSERT_TRUE(fd) << fd.error().message;
    EXPECT_EQ(::fcntl(fd->get(), F_GETFL) & (O_NONBLOCK | O_ACCMODE), O_RDWR);
    EXPECT_EQ(::fcntl(fd->get(), F_GETFD) & FD_CLOEXEC, FD_CLOEXEC);
    auto text = readLimited(fd->get(), dir.file("recording"), 14);
    ASSERT_TRUE(text) << text.error().message;
    EXPECT_EQ(*text, "line 1\nline 2\n");
    // The descriptor stays usable: a writer appends after what it read.
    ASSERT_EQ(::write(fd->get(), "line 3\n", 7), 7);
    EXPECT_EQ(*readFileLimited(dir.file("recording"), 21), "line 1\nline 2\nline 3\n");
}

TEST(FileRead, RefusesAFileLargerThanTheLimitWithoutReadingIt) {
    TempDir dir;
    writeText(dir.file("big"), std::string(4097, 'x'));
    auto text = readFileLimited(dir.file("big"), 4096);
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, -EFBIG);
    EXPECT_EQ(text.error().message,
              "Failed to read " + dir.file("big") + ": 4097 bytes, larger than 4096");
    EXPECT_EQ(readFileLimited(dir.file("big"), 4097)->size(), 4097u);
    writeText(dir.file("empty"), "");
    EXPECT_EQ(*readFileLimited(dir.file("empty"), 0), "");
}

TEST(FileRead, StopsAFileThatReadsLongerThanItsSize) {
    // A file of /proc says it has 0 bytes and reads more: what a file that
    // grows while it is read looks like.
    auto text = readFileLimited("/proc/self/status", 64);
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, -EFBIG);
    EXPECT_EQ(text.error().message, "Failed to read /proc/self/status: larger than 64 bytes");
    EXPECT_TRUE(readFileLimited("/proc/self/status", 1 << 20));
}

} // namespace
} // namespace accel
