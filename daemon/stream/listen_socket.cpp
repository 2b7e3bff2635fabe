// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/listen_socket.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fcntl.h>
#include <fmt/core.h>
#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include "base/log.h"

namespace accel::stream {

namespace {

std::string errnoText(int error) {
    return std::strerror(error);
}

Result<sockaddr_un> unixAddress(const std::string& path) {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (path.empty() || path.size() >= sizeof(address.sun_path))
        return fail(-ENAMETOOLONG, fmt::format("Invalid socket path \"{}\": empty or longer than "
                                               "{} bytes",
                                               path, sizeof(address.sun_path) - 1));
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    return address;
}

// A socket file nobody accepts on is left over from a crash: remove it.  A
// live one means another daemon serves it; anything else is not ours.
Result<void> removeStale(const std::string& path, const sockaddr_un& address) {
    struct stat st {};
    if (lstat(path.c_str(), &st) < 0) {
        if (errno == ENOENT)
            return {};
        return fail(-errno, fmt::format("Failed to stat {}: {}", path, errnoText(errno)));
    }
    if (!S_ISSOCK(st.st_mode))
        return fail(-EEXIST, fmt::format("Failed to create socket {}: a file that is not a socket "
                                         "is in the way",
                                         path));
    UniqueFd probe(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (!probe)
        return fail(-errno, fmt::format("Failed to create a socket: {}", errnoText(errno)));
    if (connect(probe.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0)
        return fail(-EADDRINUSE,
                    fmt::format("Failed to create socket {}: another server is listening", path));
    log::info("Removing stale socket {}", path);
    if (unlink(path.c_str()) < 0 && errno != ENOENT)
        return fail(-errno,
                    fmt::format("Failed to remove stale socket {}: {}", path, errnoText(errno)));
    return {};
}

Result<void> applyPermissions(const std::string& path, mode_t mode, const std::string& group) {
    if (chmod(path.c_str(), mode) < 0)
        return fail(-errno,
                    fmt::format("Failed to set mode {:o} on {}: {}", mode, path, errnoText(errno)));
    if (group.empty())
        return {};
    std::vector<char> buffer(16384);
    struct group entry {};
    struct group* found = nullptr;
    const int error = getgrnam_r(group.c_str(), &entry, buffer.data(), buffer.size(), &found);
    if (error != 0 || !found) {
        log::debug("Group {} does not exist; socket {} keeps its group", group, path);
        return {};
    }
    // Readable by its owner only is safe, so a failure here is not fatal.
    if (chown(path.c_str(), static_cast<uid_t>(-1), found->gr_gid) < 0)
        log::warning("Failed to give socket {} to group {}: {}, ignoring", path, group,
                     errnoText(errno));
    return {};
}

} // namespace

Result<UniqueFd> createListenSocket(const std::string& path, mode_t mode,
                                    const std::string& group) {
    auto address = unixAddress(path);
    if (!address)
        return std::unexpected(address.error());

    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(parent, ec);
        if (ec)
            return fail(-ec.value(), fmt::format("Failed to create directory {}: {}",
                                                 parent.string(), ec.message()));
    }
    if (auto stale = removeStale(path, *address); !stale)
        return std::unexpected(stale.error());

    UniqueFd fd(socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
    if (!fd)
        return fail(-errno, fmt::format("Failed to create a socket: {}", errnoText(errno)));
    if (bind(fd.get(), reinterpret_cast<const sockaddr*>(&*address), sizeof(*address)) < 0)
        return fail(-errno, fmt::format("Failed to bind {}: {}", path, errnoText(errno)));
    if (auto perms = applyPermissions(path, mode, group); !perms) {
        unlink(path.c_str());
        return std::unexpected(perms.error());
    }
    if (listen(fd.get(), SOMAXCONN) < 0) {
        const int error = errno;
        unlink(path.c_str());
        return fail(-error, fmt::format("Failed to listen on {}: {}", path, errnoText(error)));
    }
    return fd;
}

Result<UniqueFd> adoptListenSocket(int raw) {
    UniqueFd fd(raw);
    const int r = sd_is_socket_unix(fd.get(), SOCK_STREAM, /*listening=*/1, nullptr, 0);
    if (r < 0)
        return fail(r,
                    fmt::format("Failed to check inherited socket fd {}: {}", raw, errnoText(-r)));
    if (r == 0)
        return fail(-ENOTSOCK,
                    fmt::format("Inherited fd {} is not a listening AF_UNIX stream socket", raw));
    const int flags = fcntl(fd.get(), F_GETFL);
    if (flags < 0 || fcntl(fd.get(), F_SETFL, flags | O_NONBLOCK) < 0 ||
        fcntl(fd.get(), F_SETFD, FD_CLOEXEC) < 0)
        return fail(-errno, fmt::format("Failed to make inherited socket fd {} non-blocking: {}",
                                        raw, errnoText(errno)));
    return fd;
}

std::string boundPath(int fd) {
    sockaddr_un address{};
    socklen_t length = sizeof(address);
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) < 0)
        return {};
    const size_t offset = offsetof(sockaddr_un, sun_path);
    if (length <= offset || address.sun_path[0] == '\0')
        return {};
    return std::string(address.sun_path, strnlen(address.sun_path, length - offset));
}

} // namespace accel::stream
