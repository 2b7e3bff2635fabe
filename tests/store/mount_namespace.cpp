// SPDX-License-Identifier: LGPL-2.1-or-later
#include "mount_namespace.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/core.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

namespace accel::test {

namespace {

std::string errnoText(const char* what) {
    return fmt::format("{}: {}", what, std::strerror(errno));
}

bool writeFile(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    return bool(out.flush());
}

std::string enterNamespace() {
    uid_t uid = ::getuid();
    gid_t gid = ::getgid();
    if (uid == 0) {
        if (::unshare(CLONE_NEWNS) < 0)
            return errnoText("unshare(CLONE_NEWNS)");
    } else {
        if (::unshare(CLONE_NEWUSER | CLONE_NEWNS) < 0)
            return errnoText("unshare(CLONE_NEWUSER | CLONE_NEWNS)");
        if (!writeFile("/proc/self/setgroups", "deny") ||
            !writeFile("/proc/self/uid_map", fmt::format("0 {} 1", uid)) ||
            !writeFile("/proc/self/gid_map", fmt::format("0 {} 1", gid)))
            return "Failed to write the user namespace's id maps";
    }
    // Nothing mounted here may propagate back to the host.
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) < 0)
        return errnoText("mount --make-rprivate /");
    return {};
}

} // namespace

ChildResult runInMountNamespace(const std::function<std::string()>& check) {
    int pipeFds[2];
    if (::pipe2(pipeFds, O_CLOEXEC) < 0)
        return {false, errnoText("pipe2")};
    pid_t pid = ::fork();
    if (pid < 0)
        return {false, errnoText("fork")};
    if (pid == 0) {
        ::close(pipeFds[0]);
        std::string setup = enterNamespace();
        // First byte: 'N' no namespace, 'R' ran; then the message.
        std::string reply = setup.empty() ? "R" + check() : "N" + setup;
        (void)!::write(pipeFds[1], reply.data(), reply.size());
        ::_exit(0);
    }
    ::close(pipeFds[1]);
    std::string reply;
    char buffer[512];
    ssize_t n;
    while ((n = ::read(pipeFds[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR))
        if (n > 0)
            reply.append(buffer, size_t(n));
    ::close(pipeFds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (reply.empty())
        return {true, fmt::format("child died (status {:#x}) without a result", status)};
    return {reply[0] == 'R', reply.substr(1)};
}

std::string mountTmpfs(const std::string& dir, size_t sizeBytes) {
    std::string options = fmt::format("size={},mode=0755", sizeBytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) < 0)
        return errnoText("mount tmpfs");
    return {};
}

std::string remountReadOnly(const std::string& dir) {
    if (::mount(nullptr, dir.c_str(), nullptr, MS_REMOUNT | MS_RDONLY | MS_NOSUID | MS_NODEV,
                nullptr) < 0)
        return errnoText("remount read-only");
    return {};
}

} // namespace accel::test
