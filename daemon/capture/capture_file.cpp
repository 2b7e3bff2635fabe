// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <cstdint>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/file_read.h"
#include "base/number_format.h"
#include "capture/capture.h"
#include "capture/recording.h"
#include "capture/text_rows.h"

namespace accel {

namespace {

std::unexpected<Error> tooLarge(const std::string& path) {
    return fail(-EFBIG, fmt::format("{} is larger than {} MiB: a calibration capture is a few "
                                    "megabytes; split the file or cut the recording to the poses",
                                    path, kMaxCaptureFileBytes >> 20));
}

// The file a person named: a regular file (a link they made is theirs to
// follow), opened without blocking, refused before reading when it is over
// the cap.
Result<UniqueFd> openCaptureFile(const std::string& path) {
    auto fd = openRegularFile(path, O_RDONLY, Links::Follow);
    if (!fd)
        return std::unexpected(fd.error());
    struct stat st {};
    if (::fstat(fd->get(), &st) < 0)
        return fail(-errno, fmt::format("Failed to read {}: {}", path, std::strerror(errno)));
    if (static_cast<uint64_t>(st.st_size) > kMaxCaptureFileBytes)
        return tooLarge(path);
    return fd;
}

Result<std::string> readOpened(int fd, const std::string& path) {
    auto text = readLimited(fd, path, kMaxCaptureFileBytes);
    if (!text && text.error().code == -EFBIG)
        return tooLarge(path); // it grew while it was read
    return text;
}

// A JSON document starts with '{' (after blanks); a recording never does.
// Decided from the file's first bytes.
bool looksLikeJson(int fd) {
    char buffer[4096];
    const ssize_t n = ::pread(fd, buffer, sizeof(buffer), 0);
    const std::string_view start(buffer, n > 0 ? static_cast<size_t>(n) : 0);
    const size_t first = start.find_first_not_of(" \t\r\n");
    return first != std::string_view::npos && start[first] == '{';
}

} // namespace

Result<std::string> readCaptureFile(const std::string& path) {
    auto fd = openCaptureFile(path);
    if (!fd)
        return std::unexpected(fd.error());
    return readOpened(fd->get(), path);
}

Result<Capture> loadCaptureFile(const std::string& path, double scale) {
    auto fd = openCaptureFile(path);
    if (!fd)
        return std::unexpected(fd.error());
    if (looksLikeJson(fd->get())) {
        // Parsed as it is read: only the samples are held.
        auto capture = readCaptureJson(fd->get(), path);
        if (!capture)
            return fail(capture.error(), path);
        return capture;
    }
    // Read as it is parsed: only the samples are held.
    const auto recording = readRecording(fd->get());
    if (!recording)
        return fail(recording.error(), path);
    auto capture = captureFromRecording(*recording, scale > 0 ? scale : kMpu6050Scale2g,
                                        intervalOptionsFor(*recording));
    if (!capture)
        return fail(capture.error(), path);
    return capture;
}

Result<Recording> loadRecordingFile(const std::string& path, const std::string& gyroPath) {
    auto fd = openCaptureFile(path);
    if (!fd)
        return std::unexpected(fd.error());
    if (looksLikeJson(fd->get()))
        return fail(-EINVAL, fmt::format("{}: a capture file, not a recording: the gyroscope is "
                                         "fitted from a continuous recording",
                                         path));
    auto recording = readRecording(fd->get());
    if (!recording)
        return fail(recording.error(), path);
    if (!gyroPath.empty()) {
        auto gyroFd = openCaptureFile(gyroPath);
        if (!gyroFd)
            return std::unexpected(gyroFd.error());
        if (auto read = readGyroRecording(gyroFd->get(), *recording); !read)
            return fail(read.error(), gyroPath);
    }
    return recording;
}

namespace {

Result<Capture> parseMeansRows(TableRows& rows) {
    Capture capture;
    capture.meansOnly = true;
    capture.unitsStated = false;
    capture.scale = kMpu6050Scale2g;
    int columns[3] = {0, 1, 2};
    size_t dropped = 0;
    std::string firstDropped;
    bool first = true;
    std::string_view line;
    while (rows.next(line)) {
        const size_t number = rows.number();
        const auto fields = splitRow(line);
        if (first) {
            first = false;
            // A header names the columns; a first row of numbers is data.
            if (!parseDouble(fields.front())) {
                int found = 0;
                for (size_t i = 0; i < fields.size(); ++i) {
                    std::string name(fields[i]);
                    for (char& c : name)
                        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
                    for (int a = 0; a < 3; ++a) {
                        const char* names[3][3] = {
                            {"ax", "x", "accel_x"}, {"ay", "y", "accel_y"}, {"az", "z", "accel_z"}};
                        for (const char* candidate : names[a])
                            if (name == candidate) {
                                columns[a] = static_cast<int>(i);
                                ++found;
                            }
                    }
                }
                if (found != 3)
                    return fail(-EINVAL, fmt::format("Failed to parse means: line {}: a header "
                                                     "must name ax, ay and az",
                                                     number));
                continue;
            }
        }
        std::array<double, 3> mean{};
        bool ok = fields.size() >= 3;
        for (int a = 0; a < 3 && ok; ++a) {
            const size_t column = static_cast<size_t>(columns[a]);
            const auto value = column < fields.size() ? parseDouble(fields[column]) : std::nullopt;
            ok = value.has_value();
            if (ok)
                mean[a] = *value;
        }
        if (!ok) {
            if (dropped++ == 0)
                firstDropped = fmt::format("line {}", number);
            continue;
        }
        if (capture.poses.size() >= kMaxCapturePoses)
            return fail(-EFBIG,
                        fmt::format("Failed to parse means: more than {} poses", kMaxCapturePoses));
        RawPose pose;
        pose.label = fmt::format("row {}", number);
        pose.counts.push_back(mean);
        capture.poses.push_back(std::move(pose));
    }
    if (dropped > 0)
        capture.warnings.push_back(
            fmt::format("dropped {} rows that were short or not numbers (the first: {})", dropped,
                        firstDropped));
    if (!rows.error().empty())
        return fail(-EIO, "Failed to read means: " + rows.error());
    if (capture.poses.empty())
        return fail(-EINVAL, "Failed to parse means: no rows of ax, ay, az");
    return capture;
}

} // namespace

Result<Capture> parseMeans(std::string_view text) {
    TableRows rows(text);
    return parseMeansRows(rows);
}

Result<Capture> loadMeansFile(const std::string& path) {
    auto fd = openCaptureFile(path);
    if (!fd)
        return std::unexpected(fd.error());
    TableRows rows(fd->get()); // read as it is parsed
    auto capture = parseMeansRows(rows);
    if (!capture)
        return fail(capture.error(), path);
    return capture;
}

} // namespace accel
