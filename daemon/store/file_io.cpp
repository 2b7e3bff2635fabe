// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/file_io.h"

#include <cerrno>
#include <cstring>
#include <random>

#include <dirent.h>
#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/log.h"
#include "base/unique_fd.h"

namespace accel {

namespace {

std::unexpected<Error> failErrno(int error, std::string_view what, std::string_view path) {
    return fail(-error, fmt::format("Failed to {} {}: {}", what, path, std::strerror(error)));
}

Result<void> writeAll(int fd, std::string_view data, const std::string& path) {
    while (!data.empty()) {
        ssize_t n = ::write(fd, data.data(), data.size());
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return failErrno(errno, "write", path);
        data.remove_prefix(size_t(n));
    }
    return {};
}

std::string temporaryName(std::string_view base) {
    std::random_device random;
    return fmt::format(".{}.{:08x}{:08x}", base, random(), random());
}

// Splits "/etc/accelcal/calibration/calibration.conf" into its directory and name.
std::pair<std::string, std::string> splitPath(const std::string& path) {
    auto slash = path.rfind('/');
    if (slash == std::string::npos)
        return {".", path};
    return {slash == 0 ? "/" : path.substr(0, slash), path.substr(slash + 1)};
}

/*
 * A new file in `dirFd` that no one else can see yet.  With O_TMPFILE a crash
 * before the link leaves nothing behind; the fallback (file systems without
 * O_TMPFILE) is a hidden name that is removed on every failure path.
 */
struct TemporaryFile {
    UniqueFd fd;
    std::string name; // set once the file has a name in the directory
};

Result<TemporaryFile> createTemporary(int dirFd, const std::string& dir, const std::string& base,
                                      mode_t mode) {
    TemporaryFile file;
    file.fd.reset(::openat(dirFd, ".", O_TMPFILE | O_WRONLY | O_CLOEXEC, mode));
    if (file.fd)
        return file;
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL)
        return failErrno(errno, "create a temporary file in", dir);
    file.name = temporaryName(base);
    file.fd.reset(
        ::openat(dirFd, file.name.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, mode));
    if (!file.fd)
        return failErrno(errno, "create a temporary file in", dir);
    return file;
}

// Gives an O_TMPFILE file a (hidden, temporary) name so that it can be
// renamed over the target: linkat() cannot replace an existing file.
Result<void> linkTemporary(TemporaryFile& file, int dirFd, const std::string& dir,
                           const std::string& base) {
    if (!file.name.empty())
        return {};
    std::string proc = fmt::format("/proc/self/fd/{}", file.fd.get());
    for (int attempt = 0; attempt < 16; ++attempt) {
        std::string name = temporaryName(base);
        if (::linkat(AT_FDCWD, proc.c_str(), dirFd, name.c_str(), AT_SYMLINK_FOLLOW) == 0) {
            file.name = std::move(name);
            return {};
        }
        if (errno != EEXIST)
            return failErrno(errno, "link a temporary file in", dir);
    }
    return failErrno(EEXIST, "link a temporary file in", dir);
}

// Removes temporary files of earlier writes that a crash (SIGKILL between
// linkTemporary() and the rename) left behind.  accelcald is the only writer
// of the store, so any such name is stale by the time a new write starts.
void removeStaleTemporaries(int dirFd, std::string_view base) {
    const std::string prefix = fmt::format(".{}.", base);
    UniqueFd scanFd(::openat(dirFd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    DIR* dir = scanFd ? ::fdopendir(scanFd.get()) : nullptr;
    if (!dir)
        return;
    scanFd.release(); // closedir() closes it
    while (const struct dirent* entry = ::readdir(dir)) {
        const std::string_view name(entry->d_name);
        const bool ours =
            name.size() == prefix.size() + 16 && name.starts_with(prefix) &&
            name.find_first_not_of("0123456789abcdef", prefix.size()) == std::string_view::npos;
        if (ours && ::unlinkat(dirFd, entry->d_name, 0) == 0)
            log::notice("Removed {}, left by an interrupted write", entry->d_name);
    }
    ::closedir(dir);
}

} // namespace

Result<void> writeFileAtomic(const std::string& path, std::string_view contents, mode_t mode) {
    auto [dir, base] = splitPath(path);
    UniqueFd dirFd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (!dirFd)
        return failErrno(errno, "open directory", dir);

    removeStaleTemporaries(dirFd.get(), base);
    auto file = createTemporary(dirFd.get(), dir, base, mode);
    if (!file)
        return fail(file.error().code, file.error().message);

    auto result = [&]() -> Result<void> {
        // The umask may have narrowed `mode`; the file is meant to be read
        // by calib-wizard as any user.
        if (::fchmod(file->fd.get(), mode) < 0)
            return failErrno(errno, "set the mode of a temporary file in", dir);
        if (auto ok = writeAll(file->fd.get(), contents, path); !ok)
            return ok;
        if (::fsync(file->fd.get()) < 0)
            return failErrno(errno, "sync", path);
        if (auto ok = linkTemporary(*file, dirFd.get(), dir, base); !ok)
            return ok;
        if (::renameat(dirFd.get(), file->name.c_str(), dirFd.get(), base.c_str()) < 0)
            return failErrno(errno, "rename a temporary file to", path);
        file->name.clear();
        return {};
    }();
    if (!result) {
        if (!file->name.empty())
            ::unlinkat(dirFd.get(), file->name.c_str(), 0);
        return result;
    }

    // The new file is in place; only its durability across a power cut is
    // in question now, and reporting a failure would wrongly suggest that the
    // old file is still there.
    if (::fsync(dirFd.get()) < 0)
        log::warning("Failed to sync directory {}: {}", dir, std::strerror(errno));
    return {};
}

} // namespace accel
