// SPDX-License-Identifier: LGPL-2.1-or-later
#include "capture/recording.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "base/number_format.h"
#include "capture/text_rows.h"

namespace accel {

namespace {

std::string lower(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

std::vector<std::string_view> splitFields(std::string_view line, bool comma) {
    std::vector<std::string_view> fields;
    if (comma) {
        size_t pos = 0;
        while (true) {
            const size_t next = line.find(',', pos);
            fields.push_back(trimBlanks(line.substr(pos, next - pos)));
            if (next == std::string_view::npos)
                break;
            pos = next + 1;
        }
    } else {
        size_t pos = 0;
        while (pos < line.size()) {
            while (pos < line.size() && std::isspace(static_cast<unsigned char>(line[pos])))
                ++pos;
            size_t end = pos;
            while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end])))
                ++end;
            if (end > pos)
                fields.push_back(line.substr(pos, end - pos));
            pos = end;
        }
    }
    return fields;
}

bool nextLine(TextLines& reader, std::string_view& line, size_t& number) {
    if (!reader.next(line))
        return false;
    number = reader.number();
    return true;
}

// The rate from the time column: the mean step over the whole recording.
// Not the median step: imu_tk's t265 file prints its 200 Hz times to 0.01 s,
// so its steps are 0 and 0.01 and their median says 100 Hz.  A dropped
// sample moves the mean by a part in the recording's length.
std::optional<double> rateFromTimes(const std::vector<double>& times) {
    if (times.size() < 2)
        return std::nullopt;
    for (size_t i = 1; i < times.size(); ++i)
        if (times[i] < times[i - 1])
            return std::nullopt;
    const double step = (times.back() - times.front()) / double(times.size() - 1);
    if (!(step > 0) || !std::isfinite(step))
        return std::nullopt;
    return 1.0 / step;
}

void dropRow(Recording& recording, std::string why) {
    if (recording.droppedRows++ == 0)
        recording.firstDropped = std::move(why);
}

// The fields at `indices` of line `number` as numbers; nullopt, the row
// dropped and the first field that is not one named, otherwise.
template <size_t N>
std::optional<std::array<double, N>> rowNumbers(Recording& recording, size_t number,
                                                const std::vector<std::string_view>& fields,
                                                const std::array<int, N>& indices) {
    std::array<double, N> values{};
    for (size_t i = 0; i < N; ++i) {
        const auto value = parseDouble(fields[indices[i]]);
        if (!value) {
            dropRow(recording, fmt::format("line {}: field {} (\"{}\") is not a number", number,
                                           indices[i] + 1, fields[indices[i]]));
            return std::nullopt;
        }
        values[i] = *value;
    }
    return values;
}

struct Columns {
    int x = -1, y = -1, z = -1, t = -1;
    std::array<int, 3> gyro{-1, -1, -1};
    size_t count = 0;

    bool hasGyro() const { return gyro[0] >= 0 && gyro[1] >= 0 && gyro[2] >= 0; }
};

std::optional<Columns> headerColumns(const std::vector<std::string_view>& fields) {
    Columns columns;
    columns.count = fields.size();
    for (size_t i = 0; i < fields.size(); ++i) {
        const std::string name = lower(fields[i]);
        const int index = static_cast<int>(i);
        if (name == "ax" || name == "accel_x" || name == "x")
            columns.x = index;
        else if (name == "ay" || name == "accel_y" || name == "y")
            columns.y = index;
        else if (name == "az" || name == "accel_z" || name == "z")
            columns.z = index;
        else if (name == "t" || name == "time" || name == "timestamp")
            columns.t = index;
        else if (name.size() == 2 && name[0] == 'g' && name[1] >= 'x' && name[1] <= 'z')
            columns.gyro[size_t(name[1] - 'x')] = index; // gx, gy, gz
        else if (name.size() == 6 && name.starts_with("gyro_") && name[5] >= 'x' && name[5] <= 'z')
            columns.gyro[size_t(name[5] - 'x')] = index; // gyro_x, ...
    }
    if (columns.x < 0 || columns.y < 0 || columns.z < 0)
        return std::nullopt;
    return columns;
}

std::unexpected<Error> tooManySamples() {
    return fail(-EFBIG, fmt::format("more than {} samples: cut the recording to the "
                                    "calibration's poses",
                                    kMaxCaptureSamples));
}

Result<Recording> parseCsv(TextLines& reader) {
    Recording recording;
    std::string_view line;
    size_t number = 0;
    std::optional<Columns> columns;
    std::optional<double> declaredRate;

    // "key,value" lines, until the column header.
    while (!columns && nextLine(reader, line, number)) {
        const auto fields = splitFields(line, true);
        columns = headerColumns(fields);
        if (columns)
            break;
        if (fields.size() != 2)
            return fail(-EINVAL, fmt::format("line {}: expected a \"key,value\" line or a column "
                                             "header with ax, ay, az",
                                             number));
        const std::string key = lower(fields[0]);
        const auto value = parseDouble(fields[1]);
        if (key == "fs" || key == "rate_hz" || key == "rate" || key == "sample rate") {
            if (!value || *value <= 0)
                return fail(-EINVAL, fmt::format("line {}: rate \"{}\" is not a positive number",
                                                 number, fields[1]));
            declaredRate = *value;
        } else if (key == "initialization time" && value && *value > 0) {
            recording.initStaticSeconds = *value;
        }
    }
    if (!columns)
        return fail(-EINVAL, "no column header naming ax, ay, az");

    while (nextLine(reader, line, number)) {
        const auto fields = splitFields(line, true);
        if (fields.size() != columns->count) {
            dropRow(recording, fmt::format("line {}: expected {} fields, found {}", number,
                                           columns->count, fields.size()));
            continue;
        }
        const auto sample =
            rowNumbers(recording, number, fields, std::array{columns->x, columns->y, columns->z});
        if (!sample)
            continue;
        if (recording.counts.size() >= kMaxCaptureSamples)
            return tooManySamples();
        std::optional<std::array<double, 3>> rate;
        if (columns->hasGyro()) {
            rate = rowNumbers(recording, number, fields, columns->gyro);
            if (!rate)
                continue;
        }
        if (columns->t >= 0) {
            const auto t = parseDouble(fields[columns->t]);
            if (!t) {
                dropRow(recording, fmt::format("line {}: time \"{}\" is not a number", number,
                                               fields[columns->t]));
                continue;
            }
            recording.timesS.push_back(*t);
        }
        recording.counts.push_back(*sample);
        if (rate)
            recording.gyro.push_back(*rate);
    }

    if (recording.counts.empty())
        return recording; // parseRecording() says why
    if (declaredRate)
        recording.rateHz = *declaredRate;
    else if (const auto rate = rateFromTimes(recording.timesS))
        recording.rateHz = *rate;
    else
        return fail(-EINVAL, "no sample rate: add a \"Fs,RATE\" line before the column header");
    return recording;
}

// imu_tk's text matrices: "t ax ay az" per line, separated by blanks.
Result<Recording> parseWhitespace(TextLines& reader) {
    Recording recording;
    std::string_view line;
    size_t number = 0;
    while (nextLine(reader, line, number)) {
        const auto fields = splitFields(line, false);
        if (fields.size() != 4) {
            dropRow(recording, fmt::format("line {}: expected 4 fields (t ax ay az), found {}",
                                           number, fields.size()));
            continue;
        }
        const auto values = rowNumbers(recording, number, fields, std::array{0, 1, 2, 3});
        if (!values)
            continue;
        if (recording.counts.size() >= kMaxCaptureSamples)
            return tooManySamples();
        recording.timesS.push_back((*values)[0]);
        recording.counts.push_back({(*values)[1], (*values)[2], (*values)[3]});
    }
    if (recording.counts.empty())
        return recording; // parseRecording() says why
    const auto rate = rateFromTimes(recording.timesS);
    if (!rate)
        return fail(-EINVAL, "no sample rate: the time column does not increase");
    recording.rateHz = *rate;
    return recording;
}

} // namespace

namespace {

Result<Recording> parseLines(TextLines& lines) {
    std::string_view first;
    if (!lines.next(first))
        return fail(-EINVAL, lines.error().empty() ? "Failed to parse recording: empty"
                                                   : "Failed to read recording: " + lines.error());
    const bool csv = first.find(',') != std::string_view::npos;
    lines.unread();
    auto recording = csv ? parseCsv(lines) : parseWhitespace(lines);
    if (recording && !lines.error().empty())
        return fail(-EIO, "Failed to read recording: " + lines.error());
    if (!recording)
        return fail(recording.error(), "Failed to parse recording");
    if (recording->counts.empty()) {
        if (recording->droppedRows > 0)
            return fail(-EINVAL, fmt::format("Failed to parse recording: no valid rows ({} "
                                             "dropped; the first: {})",
                                             recording->droppedRows, recording->firstDropped));
        return fail(-EINVAL, "Failed to parse recording: no samples");
    }
    return recording;
}

} // namespace

Result<Recording> parseRecording(std::string_view text) {
    TextLines lines(text);
    return parseLines(lines);
}

Result<Recording> readRecording(int fd) {
    TextLines lines(fd);
    return parseLines(lines);
}

Result<void> readGyroRecording(int fd, Recording& recording) {
    TextLines lines(fd);
    auto gyro = parseLines(lines);
    if (!gyro)
        return fail(gyro.error(), "the gyroscope's file");
    if (gyro->droppedRows > 0 || recording.droppedRows > 0 ||
        gyro->counts.size() != recording.counts.size())
        return fail(-EINVAL,
                    fmt::format("the gyroscope's file has {} rows ({} dropped) and the "
                                "accelerometer's {} ({} dropped): they must be recorded together, "
                                "row for row",
                                gyro->counts.size(), gyro->droppedRows, recording.counts.size(),
                                recording.droppedRows));
    recording.gyro = std::move(gyro->counts);
    return {};
}

IntervalOptions intervalOptionsFor(const Recording& recording) {
    IntervalOptions options;
    if (recording.initStaticSeconds)
        options.initStaticSeconds = *recording.initStaticSeconds;
    return options;
}

Result<Capture> captureFromRecording(const Recording& recording, double scale,
                                     const IntervalOptions& options) {
    const auto intervals = findStillIntervals(recording.counts, recording.rateHz, options);
    if (intervals.empty())
        return fail(-EINVAL, "Failed to find still intervals in the recording");

    Capture capture;
    capture.scale = scale;
    capture.rateHz = recording.rateHz;
    capture.fromRecording = true;
    capture.unitsStated = false;
    if (recording.droppedRows > 0)
        capture.warnings.push_back(fmt::format(
            "dropped {} rows of the recording that were short, long or not numbers (the first: "
            "{})",
            recording.droppedRows, recording.firstDropped));
    for (size_t i = 0; i < intervals.size(); ++i) {
        const SampleRange& range = intervals[i];
        RawPose pose;
        pose.label = fmt::format("interval {} ({:.1f}-{:.1f} s)", i + 1,
                                 static_cast<double>(range.begin) / recording.rateHz,
                                 static_cast<double>(range.end) / recording.rateHz);
        pose.counts.assign(recording.counts.begin() + static_cast<std::ptrdiff_t>(range.begin),
                           recording.counts.begin() + static_cast<std::ptrdiff_t>(range.end));
        capture.poses.push_back(std::move(pose));
    }
    return capture;
}

} // namespace accel
