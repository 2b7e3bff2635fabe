// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/thermal_recording.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

#include <fcntl.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <unistd.h>

#include "base/file_read.h"
#include "fit/gravity.h"

namespace accel::cli {

namespace {

// What a reading of an MPU6050 can be: +-16 g full scale, with margin.
constexpr double kMaxReading = 20 * kStandardGravity;
// The die temperatures the daemon accepts for a thermal model
// (Sensor.SetThermalDrift): -40..125 degC.
constexpr double kMinRecordingC = -40, kMaxRecordingC = 125;
constexpr uint64_t kMaxIntervalCount = 100'000'000;
// The gyro's +-2000 deg/s full scale, with margin: 40 rad/s.
constexpr double kMaxGyroReading = 40;

Failure badLine(const std::string& name, size_t number, const std::string& what) {
    return Failure{ExitCode::BadInput,
                   escapeControl(fmt::format("{}, line {}: {}", name, number, what))};
}

bool finiteNumber(const nlohmann::json& object, const char* key, double& out) {
    auto it = object.find(key);
    if (it == object.end() || !it->is_number())
        return false;
    out = it->get<double>();
    return std::isfinite(out);
}

bool unsignedNumber(const nlohmann::json& object, const char* key, uint64_t& out) {
    auto it = object.find(key);
    if (it == object.end() || !it->is_number_unsigned())
        return false;
    out = it->get<uint64_t>();
    return true;
}

Outcome<ThermalRecordingHeader> parseHeader(const nlohmann::json& line, const std::string& name) {
    const auto format = line.find("format");
    const std::string said =
        format != line.end() && format->is_string() ? format->get<std::string>() : std::string();
    if (said != kThermalRecordingFormat && said != kThermalRecordingFormatV2)
        return std::unexpected(
            badLine(name, 1,
                    fmt::format("not a thermal recording (its first line must say "
                                "\"format\":\"{}\" or \"{}\")",
                                kThermalRecordingFormatV2, kThermalRecordingFormat)));
    ThermalRecordingHeader header;
    header.version = said == kThermalRecordingFormatV2 ? 2 : 1;
    const auto device = line.find("device");
    if (device == line.end() || !device->is_string() || device->get<std::string>().size() > 64)
        return std::unexpected(badLine(name, 1, "\"device\" is not a device name"));
    header.device = device->get<std::string>();
    if (!finiteNumber(line, "scale", header.scale) || !(header.scale > 0 && header.scale < 1))
        return std::unexpected(badLine(name, 1, "\"scale\" is not a scale in m/s^2 per count"));
    if (!finiteNumber(line, "interval_s", header.intervalS) ||
        !(header.intervalS >= 1 && header.intervalS <= 600))
        return std::unexpected(badLine(name, 1, "\"interval_s\" is not 1 to 600 s"));
    if (!unsignedNumber(line, "started_us", header.startedUs))
        return std::unexpected(badLine(name, 1, "\"started_us\" is not a time"));
    return header;
}

// Three finite numbers within `limit` at `key`, or nullopt.
std::optional<Vec3> boundedTriple(const nlohmann::json& line, const char* key, double limit) {
    const auto v = line.find(key);
    if (v == line.end() || !v->is_array() || v->size() != 3)
        return std::nullopt;
    Vec3 out;
    for (int a = 0; a < 3; ++a) {
        const auto& value = (*v)[static_cast<size_t>(a)];
        if (!value.is_number() || !std::isfinite(value.get<double>()) ||
            std::abs(value.get<double>()) > limit)
            return std::nullopt;
        out[a] = value.get<double>();
    }
    return out;
}

Outcome<ThermalInterval> parseInterval(const nlohmann::json& line, const std::string& name,
                                       size_t number, int version) {
    ThermalInterval interval;
    if (!unsignedNumber(line, "t_us", interval.timeUs))
        return std::unexpected(badLine(name, number, "\"t_us\" is not a time"));
    if (!finiteNumber(line, "temp_c", interval.temperatureC) ||
        !(interval.temperatureC >= kMinRecordingC && interval.temperatureC <= kMaxRecordingC))
        return std::unexpected(
            badLine(name, number, "\"temp_c\" is not a die temperature (-40 to 125 degC)"));
    const auto v = boundedTriple(line, "v", kMaxReading);
    if (!v)
        return std::unexpected(
            badLine(name, number, "\"v\" is not three numbers, each a reading in m/s^2"));
    interval.v = *v;
    if (version >= 2) {
        interval.gyro = boundedTriple(line, "g", kMaxGyroReading);
        if (!interval.gyro)
            return std::unexpected(
                badLine(name, number, "\"g\" is not three numbers, each a gyro reading in rad/s"));
    }
    if (!unsignedNumber(line, "n", interval.count) || interval.count == 0 ||
        interval.count > kMaxIntervalCount)
        return std::unexpected(badLine(name, number, "\"n\" is not a count of readings"));
    return interval;
}

std::string errorText(int error) {
    return std::strerror(error);
}

// A recording that cannot be read, as the command's failure: none there is
// a plain failure (nothing to resume or finish); anything else in its place
// (a link, a FIFO, a huge file) is bad input.
std::unexpected<Failure> unreadable(const Error& error, const std::string& path) {
    if (error.code == -ENOENT)
        return failure(ExitCode::Failed, error.message);
    if (error.code == -EFBIG)
        return failure(ExitCode::BadInput,
                       fmt::format("{} is larger than {} MiB: not a thermal recording (they "
                                   "stop at {} intervals)",
                                   path, kMaxRecordingBytes >> 20, kMaxRecordingIntervals));
    return failure(ExitCode::BadInput, error.message);
}

Outcome<void> syncDirectoryOf(const std::string& path) {
    const size_t slash = path.rfind('/');
    const std::string directory = slash == std::string::npos ? "."
                                  : slash == 0               ? "/"
                                                             : path.substr(0, slash);
    const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to open {}: {}", directory, errorText(errno)));
    const int rc = ::fsync(fd);
    const int e = errno;
    ::close(fd);
    if (rc < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to sync {}: {}", directory, errorText(e)));
    return {};
}

Outcome<void> lockRecording(int fd, const std::string& path) {
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0)
        return {};
    if (errno == EWOULDBLOCK)
        return failure(ExitCode::Busy, fmt::format("{} is being recorded by another "
                                                   "calib-wizard thermal",
                                                   path));
    return failure(ExitCode::Failed, fmt::format("Failed to lock {}: {}", path, errorText(errno)));
}

} // namespace

double ThermalRecordingData::lowC() const {
    double low = std::numeric_limits<double>::infinity();
    for (const ThermalInterval& i : intervals)
        low = std::min(low, i.temperatureC);
    return low;
}

double ThermalRecordingData::highC() const {
    double high = -std::numeric_limits<double>::infinity();
    for (const ThermalInterval& i : intervals)
        high = std::max(high, i.temperatureC);
    return high;
}

Outcome<ThermalRecordingData> parseThermalRecording(std::string_view text,
                                                    const std::string& name) {
    ThermalRecordingData data;
    size_t pos = 0;
    size_t number = 0;
    while (pos < text.size()) {
        const size_t newline = text.find('\n', pos);
        ++number;
        if (newline == std::string_view::npos) {
            // A write cut short by a power cut or a full disk.
            data.partialLineDropped = true;
            break;
        }
        const std::string_view line = text.substr(pos, newline - pos);
        if (line.size() > kMaxRecordingLine)
            return std::unexpected(
                badLine(name, number,
                        fmt::format("longer than {} bytes: not a line of a thermal "
                                    "recording",
                                    kMaxRecordingLine)));
        const auto json = nlohmann::json::parse(line, nullptr, false);
        if (json.is_discarded() || !json.is_object())
            return std::unexpected(badLine(name, number, "not a JSON object"));
        if (number == 1) {
            auto header = parseHeader(json, name);
            if (!header)
                return std::unexpected(header.error());
            data.header = std::move(*header);
        } else {
            if (data.intervals.size() >= kMaxRecordingIntervals)
                return std::unexpected(badLine(
                    name, number,
                    fmt::format("more than {} intervals: not a thermal recording of this tool",
                                kMaxRecordingIntervals)));
            auto interval = parseInterval(json, name, number, data.header.version);
            if (!interval)
                return std::unexpected(interval.error());
            data.intervals.push_back(*interval);
        }
        pos = newline + 1;
        data.completeBytes = pos;
    }
    if (data.header.scale == 0)
        return failure(ExitCode::BadInput,
                       fmt::format("{}: {}", name,
                                   text.empty() ? "empty: not a thermal recording"
                                                : "cut short in its first line: not a "
                                                  "thermal recording"));
    return data;
}

Outcome<ThermalRecordingData> loadThermalRecording(const std::string& path) {
    auto text = readFileLimited(path, kMaxRecordingBytes);
    if (!text)
        return unreadable(text.error(), path);
    return parseThermalRecording(*text, path);
}

std::string formatHeaderLine(const ThermalRecordingHeader& header) {
    const nlohmann::json line{
        {"format", header.version >= 2 ? kThermalRecordingFormatV2 : kThermalRecordingFormat},
        {"device", header.device},
        {"scale", header.scale},
        {"interval_s", header.intervalS},
        {"started_us", header.startedUs}};
    return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string formatIntervalLine(const ThermalInterval& interval) {
    // Fixed decimals: 0.001 degC is the channel's own step (1/340 degC), 1e-7
    // m/s^2 a hundredth of a count, 1e-9 rad/s a millionth of the gyro's;
    // the lines stay short and the same length.
    const std::string gyro = interval.gyro
                                 ? fmt::format(",\"g\":[{:.9f},{:.9f},{:.9f}]", interval.gyro->x(),
                                               interval.gyro->y(), interval.gyro->z())
                                 : std::string();
    return fmt::format(
        "{{\"t_us\":{},\"temp_c\":{:.4f},\"v\":[{:.7f},{:.7f},{:.7f}]{},\"n\":{}}}\n",
        interval.timeUs, interval.temperatureC, interval.v[0], interval.v[1], interval.v[2], gyro,
        interval.count);
}

Outcome<ThermalRecordingWriter>
ThermalRecordingWriter::create(const std::string& path, const ThermalRecordingHeader& header) {
    UniqueFd fd(::open(path.c_str(),
                       O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW | O_APPEND, 0644));
    if (!fd) {
        const int e = errno;
        return failure(e == EACCES || e == EPERM ? ExitCode::NotAuthorized : ExitCode::Failed,
                       fmt::format("Failed to create {}: {}{}", path, errorText(e),
                                   e == EEXIST ? " (a recording is there: --resume continues "
                                                 "it, --finish fits it)"
                                   : e == EACCES || e == EPERM
                                       ? "; give --recording PATH where you may write"
                                       : ""));
    }
    ThermalRecordingWriter writer(std::move(fd), path);
    if (auto locked = lockRecording(writer.fd_.get(), path); !locked)
        return std::unexpected(locked.error());
    if (auto written = writer.writeLine(formatHeaderLine(header)); !written)
        return std::unexpected(written.error());
    if (auto synced = syncDirectoryOf(path); !synced)
        return std::unexpected(synced.error());
    return writer;
}

Outcome<ThermalRecordingWriter> ThermalRecordingWriter::resume(const std::string& path,
                                                               ThermalRecordingData& data) {
    auto opened = openRegularFile(path, O_RDWR);
    if (!opened)
        return unreadable(opened.error(), path);
    ThermalRecordingWriter writer(std::move(*opened), path);
    const int fd = writer.fd_.get();
    // Locked before it is read: what is read is what is appended to.
    if (auto locked = lockRecording(fd, path); !locked)
        return std::unexpected(locked.error());
    auto text = readLimited(fd, path, kMaxRecordingBytes);
    if (!text)
        return unreadable(text.error(), path);
    auto parsed = parseThermalRecording(*text, path);
    if (!parsed)
        return std::unexpected(parsed.error());
    data = std::move(*parsed);
    if (data.partialLineDropped) {
        if (::ftruncate(fd, static_cast<off_t>(data.completeBytes)) < 0 || ::fdatasync(fd) < 0)
            return failure(ExitCode::Failed,
                           fmt::format("Failed to cut the incomplete last line of {}: {}", path,
                                       errorText(errno)));
    }
    if (::lseek(fd, 0, SEEK_END) < 0)
        return failure(ExitCode::Failed,
                       fmt::format("Failed to seek in {}: {}", path, errorText(errno)));
    return writer;
}

Outcome<void> ThermalRecordingWriter::append(const ThermalInterval& interval) {
    return writeLine(formatIntervalLine(interval));
}

Outcome<void> ThermalRecordingWriter::writeLine(const std::string& line) {
    size_t done = 0;
    while (done < line.size()) {
        const ssize_t n = ::write(fd_.get(), line.data() + done, line.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return failure(ExitCode::Failed,
                           fmt::format("Failed to write {}: {}", path_, errorText(errno)));
        done += static_cast<size_t>(n);
    }
    // On disk before the next interval: a power cut loses at most the one
    // being recorded.
    while (::fdatasync(fd_.get()) < 0) {
        if (errno != EINTR)
            return failure(ExitCode::Failed,
                           fmt::format("Failed to sync {}: {}", path_, errorText(errno)));
    }
    return {};
}

} // namespace accel::cli
