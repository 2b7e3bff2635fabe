// SPDX-License-Identifier: LGPL-2.1-or-later
#include "base/file_read.h"

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

namespace accel {

namespace {

std::unexpected<Error> failFileCall(int error, std::string_view what, std::string_view path) {
    return fail(-error, fmt::format("Failed to {} {}: {}", what, path, std::strerror(error)));
}

const char* fileTypeName(mode_t mode) {
    switch (mode & S_IFMT) {
    case S_IFDIR:
        return "a directory";
    case S_IFIFO:
        return "a FIFO";
    case S_IFSOCK:
        return "a socket";
    case S_IFCHR:
        return "a character device";
    case S_IFBLK:
        return "a block device";
    default:
        return "an unknown file type";
    }
}

} // namespace

Result<UniqueFd> openRegularFile(const std::string& path, int flags, Links links) {
    if (links == Links::Refuse)
        flags |= O_NOFOLLOW;
    UniqueFd fd(::open(path.c_str(), flags | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
    if (!fd && errno == ELOOP)
        return fail(-ELOOP, fmt::format("Failed to open {}: a symbolic link (not followed)", path));
    if (!fd)
        return failFileCall(errno, "open", path);
    struct stat st {};
    if (::fstat(fd.get(), &st) < 0)
        return failFileCall(errno, "stat", path);
    if (!S_ISREG(st.st_mode))
        return fail(-EINVAL, fmt::format("Failed to read {}: {}, not a regular file", path,
                                         fileTypeName(st.st_mode)));
    // O_NONBLOCK was only for the open (a FIFO would have waited in it); a
    // descriptor kept to write to is a plain one.
    const int status = ::fcntl(fd.get(), F_GETFL);
    if (status < 0 || ::fcntl(fd.get(), F_SETFL, status & ~O_NONBLOCK) < 0)
        return failFileCall(errno, "open", path);
    return fd;
}

Result<std::string> readLimited(int fd, const std::string& path, size_t maxSize) {
    struct stat st {};
    if (::fstat(fd, &st) < 0)
        return failFileCall(errno, "stat", path);
    if (st.st_size < 0 || uint64_t(st.st_size) > maxSize)
        return fail(-EFBIG, fmt::format("Failed to read {}: {} bytes, larger than {}", path,
                                        st.st_size, maxSize));
    std::string text;
    text.reserve(size_t(st.st_size));
    std::array<char, 16384> buffer;
    while (true) {
        ssize_t n = ::read(fd, buffer.data(), buffer.size());
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return failFileCall(errno, "read", path);
        if (n == 0)
            return text;
        text.append(buffer.data(), size_t(n));
        // The file may grow while it is read.
        if (text.size() > maxSize)
            return fail(-EFBIG,
                        fmt::format("Failed to read {}: larger than {} bytes", path, maxSize));
    }
}

Result<std::string> readFileLimited(const std::string& path, size_t maxSize, Links links) {
    auto fd = openRegularFile(path, O_RDONLY, links);
    if (!fd)
        return std::unexpected(fd.error());
    return readLimited(fd->get(), path, maxSize);
}

} // namespace accel
