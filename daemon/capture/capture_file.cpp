// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "base/number_format.h"
#include "capture/capture.h"
#include "capture/recording.h"
#include "capture/text_rows.h"

namespace accel {

namespace {

// A JSON document starts with '{' (after blanks); a recording never does.
bool looksLikeJson(const std::string& text) {
    const size_t first = text.find_first_not_of(" \t\r\n");
    return first != std::string::npos && text[first] == '{';
}

} // namespace

Result<std::string> readCaptureFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int err = errno ? errno : EIO;
        return fail(-err, "Failed to open " + path + ": " + std::strerror(err));
    }
    // Read at most one byte past the cap: a FIFO or /dev/zero has no size
    // to ask for beforehand.
    std::string text;
    char buffer[65536];
    while (in) {
        in.read(buffer, sizeof(buffer));
        text.append(buffer, static_cast<size_t>(in.gcount()));
        if (text.size() > kMaxCaptureFileBytes)
            return fail(-EFBIG, fmt::format("{} is larger than {} MiB: a calibration capture is "
                                            "a few megabytes; split the file or cut the "
                                            "recording to the poses",
                                            path, kMaxCaptureFileBytes >> 20));
    }
    if (in.bad())
        return fail(-EIO, "Failed to read " + path);
    return text;
}

Result<Capture> loadCaptureFile(const std::string& path, double scale) {
    const auto text = readCaptureFile(path);
    if (!text)
        return std::unexpected(text.error());
    if (looksLikeJson(*text)) {
        auto capture = parseCaptureJson(*text);
        if (!capture)
            return fail(capture.error(), path);
        return capture;
    }
    const auto recording = parseRecording(*text);
    if (!recording)
        return fail(recording.error(), path);
    auto capture = captureFromRecording(*recording, scale > 0 ? scale : kMpu6050Scale2g,
                                        intervalOptionsFor(*recording));
    if (!capture)
        return fail(capture.error(), path);
    return capture;
}

Result<Capture> parseMeans(std::string_view text) {
    Capture capture;
    capture.meansOnly = true;
    capture.unitsStated = false;
    capture.scale = kMpu6050Scale2g;
    int columns[3] = {0, 1, 2};
    size_t dropped = 0;
    std::string firstDropped;
    bool first = true;
    TableRows rows(text);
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
        if (capture.poses.size() >= kMaxPoseSamples)
            return fail(-EFBIG,
                        fmt::format("Failed to parse means: more than {} poses", kMaxPoseSamples));
        RawPose pose;
        pose.label = fmt::format("row {}", number);
        pose.counts.push_back(mean);
        capture.poses.push_back(std::move(pose));
    }
    if (dropped > 0)
        capture.warnings.push_back(
            fmt::format("dropped {} rows that were short or not numbers (the first: {})", dropped,
                        firstDropped));
    if (capture.poses.empty())
        return fail(-EINVAL, "Failed to parse means: no rows of ax, ay, az");
    return capture;
}

Result<Capture> loadMeansFile(const std::string& path) {
    const auto text = readCaptureFile(path);
    if (!text)
        return std::unexpected(text.error());
    auto capture = parseMeans(*text);
    if (!capture)
        return fail(capture.error(), path);
    return capture;
}

} // namespace accel
