// SPDX-License-Identifier: LGPL-2.1-or-later
#include "emu_control.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>

#include <Eigen/Dense>
#include <sys/socket.h>
#include <sys/un.h>

#include "base/number_format.h"

namespace accel::test {

Result<EmuControl> EmuControl::connect() {
    const char* path = getenv("ACCELCAL_EMU_CONTROL");
    if (!path)
        return fail(-ENOENT, "ACCELCAL_EMU_CONTROL is not set: run under emulated-mpu6050");
    UniqueFd fd(socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    strncpy(addr.sun_path, path, sizeof(addr.sun_path) - 1);
    if (!fd || ::connect(fd.get(), reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0)
        return fail(-errno, std::string("Failed to connect to the emulator: ") + strerror(errno));
    return EmuControl(std::move(fd));
}

Result<std::string> EmuControl::command(const std::string& line) {
    std::string out = line + "\n";
    if (::send(fd_.get(), out.data(), out.size(), MSG_NOSIGNAL) != ssize_t(out.size()))
        return fail(-errno, "Failed to send to the emulator");
    size_t nl;
    while ((nl = buffered_.find('\n')) == std::string::npos) {
        char buf[4096];
        ssize_t n = ::recv(fd_.get(), buf, sizeof(buf), 0);
        if (n <= 0)
            return fail(-EPIPE, "The emulator closed the control socket");
        buffered_.append(buf, size_t(n));
    }
    std::string reply = buffered_.substr(0, nl);
    buffered_.erase(0, nl + 1);
    if (reply == "ok")
        return std::string();
    if (reply.starts_with("ok "))
        return reply.substr(3);
    return fail(-EINVAL, reply);
}

Result<int64_t> EmuControl::changeAt(const std::string& line) {
    Result<std::string> reply = command(line);
    if (!reply)
        return std::unexpected(reply.error());
    size_t pos = reply->find("t_ns=");
    if (pos == std::string::npos)
        return fail(-EINVAL, "No t_ns in reply: " + *reply);
    std::optional<long long> t = parseInteger(reply->substr(pos + 5));
    if (!t)
        return fail(-EINVAL, "Bad t_ns in reply: " + *reply);
    return *t;
}

Result<nlohmann::json> EmuControl::status() {
    Result<std::string> reply = command("status");
    if (!reply)
        return std::unexpected(reply.error());
    nlohmann::json j = nlohmann::json::parse(*reply, nullptr, false);
    if (j.is_discarded())
        return fail(-EINVAL, "The emulator's status is not JSON: " + *reply);
    return j;
}

Result<nlohmann::json> EmuControl::truth() {
    const char* path = getenv("ACCELCAL_EMU_TRUTH");
    if (!path)
        return fail(-ENOENT, "ACCELCAL_EMU_TRUTH is not set: run under emulated-mpu6050");
    std::ifstream in(path);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded())
        return fail(-EINVAL, std::string("The truth file is not JSON: ") + path);
    return j;
}

std::array<double, 3> EmuControl::expectedCounts(const nlohmann::json& truth,
                                                 std::array<double, 3> direction, double scale) {
    Eigen::Matrix3d s;
    Eigen::Vector3d o;
    for (int r = 0; r < 3; ++r) {
        o[r] = truth["O_true"][r].get<double>();
        for (int c = 0; c < 3; ++c)
            s(r, c) = truth["S_true"][r][c].get<double>();
    }
    Eigen::Vector3d d(direction[0], direction[1], direction[2]);
    Eigen::Vector3d v = s.inverse() * (truth["gravity"].get<double>() * d.normalized()) + o;
    return {v[0] / scale, v[1] / scale, v[2] / scale};
}

} // namespace accel::test
