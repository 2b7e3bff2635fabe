// SPDX-License-Identifier: LGPL-2.1-or-later
#include "metrics/metrics_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/file_read.h"
#include "base/unique_fd.h"

namespace accel {

namespace {

std::unexpected<Error> osError(int error, std::string_view what, const std::string& directory) {
    return fail(-error, fmt::format("Failed to {} in {}: {}", what, directory, strerror(error)));
}

Result<UniqueFd> openDirectory(const std::string& directory) {
    UniqueFd fd(open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (fd)
        return fd;
    const int error = errno;
    struct stat link {};
    if ((error == ELOOP || error == ENOTDIR) && lstat(directory.c_str(), &link) == 0 &&
        S_ISLNK(link.st_mode))
        return fail(-ELOOP, fmt::format("{} is a symbolic link: refusing to write metrics "
                                        "there (name the directory itself)",
                                        directory));
    if (error == ENOTDIR)
        return fail(-ENOTDIR, fmt::format("{} is not a directory", directory));
    return fail(-error, fmt::format("Failed to open the metrics directory {}: {}", directory,
                                    strerror(error)));
}

Result<void> checkOwner(int dirFd, const std::string& directory) {
    struct stat st {};
    if (fstat(dirFd, &st) < 0)
        return osError(errno, "look at the metrics directory", directory);
    const uid_t self = geteuid();
    if (st.st_uid != self && st.st_uid != 0)
        return fail(-EPERM, fmt::format("{} belongs to uid {}, neither to accelcald (uid {}) nor "
                                        "to root: refusing to write metrics there",
                                        directory, st.st_uid, self));
    if ((st.st_mode & S_IWOTH) && !(st.st_mode & S_ISVTX))
        return fail(-EPERM, fmt::format("{} is writable by every user: refusing to write "
                                        "metrics there",
                                        directory));
    return {};
}

Result<void> writeAll(int fd, std::string_view text) {
    while (!text.empty()) {
        ssize_t n = write(fd, text.data(), text.size());
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return fail(-errno, strerror(errno));
        text.remove_prefix(size_t(n));
    }
    return {};
}

Result<UniqueFd> openCheckedDirectory(const std::string& directory) {
    Result<UniqueFd> dir = openDirectory(directory);
    if (!dir)
        return std::unexpected(dir.error());
    if (Result<void> owner = checkOwner(dir->get(), directory); !owner)
        return std::unexpected(owner.error());
    return dir;
}

} // namespace

Result<void> writeMetricsFile(const std::string& directory, std::string_view text) {
    return replaceFileIn(directory, kMetricsFileName, text);
}

Result<void> replaceFileIn(const std::string& directory, std::string_view name,
                           std::string_view text) {
    Result<UniqueFd> dir = openCheckedDirectory(directory);
    if (!dir)
        return std::unexpected(dir.error());
    const std::string temporary = fmt::format(".{}.{}.tmp", name, getpid());
    const std::string target(name);
    unlinkat(dir->get(), temporary.c_str(), 0); // a crashed write of this pid's; absent is fine
    UniqueFd file(openat(dir->get(), temporary.c_str(),
                         O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644));
    if (!file)
        return osError(errno, "create a metrics file", directory);
    Result<void> written = writeAll(file.get(), text);
    // Whatever the daemon's umask: the collector runs as another user.
    if (written && fchmod(file.get(), 0644) < 0)
        written = fail(-errno, strerror(errno));
    if (written && renameat(dir->get(), temporary.c_str(), dir->get(), target.c_str()) < 0)
        written = fail(-errno, strerror(errno));
    if (!written) {
        unlinkat(dir->get(), temporary.c_str(), 0);
        return fail(written.error(), fmt::format("Failed to write {}/{}", directory, target));
    }
    return {};
}

Result<std::string> readFileIn(const std::string& directory, std::string_view name,
                               size_t maxSize) {
    if (Result<UniqueFd> dir = openCheckedDirectory(directory); !dir)
        return std::unexpected(dir.error());
    return readFileLimited(directory + '/' + std::string(name), maxSize, Links::Refuse);
}

Result<void> removeMetricsFile(const std::string& directory) {
    Result<UniqueFd> dir = openCheckedDirectory(directory);
    if (!dir)
        return std::unexpected(dir.error());
    const std::string target(kMetricsFileName);
    if (unlinkat(dir->get(), target.c_str(), 0) < 0 && errno != ENOENT)
        return osError(errno, "remove " + target, directory);
    return {};
}

} // namespace accel
