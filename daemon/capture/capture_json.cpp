// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <vector>

#include <fcntl.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include "base/enum_names.h"
#include "capture/calibrate.h" // setIfPresent()
#include "capture/capture.h"

namespace accel {

namespace {

using nlohmann::json;

// Line and column (1-based) of a byte offset, for messages people can act on.
std::string lineAndColumn(size_t line, size_t column) {
    return fmt::format("line {}, column {}", line, column);
}

// Moves `line` and `column` (1-based) past `chunk`.
void advanceLineColumn(std::string_view chunk, size_t& line, size_t& column) {
    for (const char c : chunk) {
        if (c == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
}

std::string whereIs(std::string_view text, size_t offset) {
    size_t line = 1;
    size_t column = 1;
    advanceLineColumn(text.substr(0, std::min(offset, text.size())), line, column);
    return lineAndColumn(line, column);
}

// The same in a file, read again up to `offset` (only when there is an
// error to place).
std::string whereIsInFile(int fd, size_t offset) {
    size_t line = 1;
    size_t column = 1;
    char buffer[65536];
    for (size_t at = 0; at < offset;) {
        const ssize_t n =
            ::pread(fd, buffer, std::min(sizeof(buffer), offset - at), static_cast<off_t>(at));
        if (n <= 0)
            break;
        advanceLineColumn(std::string_view(buffer, static_cast<size_t>(n)), line, column);
        at += static_cast<size_t>(n);
    }
    return lineAndColumn(line, column);
}

/*
 * The capture document read as a stream of SAX events: nothing but the
 * samples is kept, so memory is 24 bytes a sample whatever the file looks
 * like (a DOM costs about 20 times the text).  Each open container is a
 * frame; the frame and the last key decide what a value means.  Returning
 * false stops the parse with error_ set.
 */
class CaptureReader {
public:
    // `size`: the document's length; `where`: the line and column of an
    // offset into it.
    CaptureReader(size_t size, std::function<std::string(size_t)> where)
        : size_(size), where_(std::move(where)) {}

    bool null() { return scalar(Scalar::Other, 0, nullptr); }
    bool boolean(bool /*value*/) { return scalar(Scalar::Other, 0, nullptr); }
    bool number_integer(json::number_integer_t value) {
        return scalar(Scalar::Number, static_cast<double>(value), nullptr);
    }
    bool number_unsigned(json::number_unsigned_t value) {
        return scalar(Scalar::Number, static_cast<double>(value), nullptr);
    }
    bool number_float(json::number_float_t value, const json::string_t& /*text*/) {
        return scalar(Scalar::Number, value, nullptr);
    }
    bool string(json::string_t& value) { return scalar(Scalar::String, 0, &value); }
    bool binary(json::binary_t& /*value*/) { return scalar(Scalar::Other, 0, nullptr); }
    bool key(json::string_t& name) {
        key_ = name;
        return true;
    }
    bool start_object(std::size_t /*elements*/) { return open(false); }
    bool start_array(std::size_t /*elements*/) { return open(true); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }

    bool parse_error(std::size_t position, const std::string& /*lastToken*/,
                     const nlohmann::detail::exception& /*ex*/) {
        // nlohmann's own text names its internals ("syntax error while
        // parsing value - invalid literal; last read: ..."); say it plainly.
        if (position > size_)
            error_ =
                fmt::format("the file is not valid JSON: it ends early (at {})", where_(size_));
        else
            error_ = fmt::format("the file is not valid JSON at {}", where_(position - 1));
        return false;
    }

    const std::string& error() const { return error_; }
    bool sawRoot() const { return sawRoot_; }

    std::optional<std::string> format;
    std::optional<double> scale, gravity, rate;
    bool scaleBad = false, gravityBad = false, rateBad = false;
    std::optional<std::string> device;
    bool sawPoses = false;
    std::vector<RawPose> poses;

private:
    enum class Frame { Top, Poses, Pose, Samples, Row, Skip };
    enum class Scalar { Number, String, Other };

    bool failWith(std::string message) {
        error_ = std::move(message);
        return false;
    }

    size_t poseNumber() const { return poses.size(); }

    bool badTemperature() {
        return failWith(fmt::format("pose {}: \"temperature_c\" must be a number of degC "
                                    "within {}..{}",
                                    poseNumber(), kDieTemperatureMinC, kDieTemperatureMaxC));
    }

    bool scalar(Scalar kind, double value, const std::string* text) {
        if (frames_.empty())
            return failWith("not a JSON object");
        switch (frames_.back()) {
        case Frame::Top:
            return topValue(kind, value, text);
        case Frame::Poses:
            return failWith(fmt::format("pose {} is not an object", poses.size() + 1));
        case Frame::Pose:
            if (key_ == "label") {
                if (kind != Scalar::String)
                    return failWith(
                        fmt::format("pose {}: \"label\" must be a string", poseNumber()));
                poses.back().label = *text;
            } else if (key_ == "samples") {
                return failWith(fmt::format("pose {}: \"samples\" must be an array", poseNumber()));
            } else if (key_ == "temperature_c") {
                if (kind != Scalar::Number || !(value >= kDieTemperatureMinC) ||
                    !(value <= kDieTemperatureMaxC))
                    return badTemperature();
                poses.back().temperatureC = value;
            }
            return true;
        case Frame::Samples:
            // A row that is not an array: dropped and counted.
            ++poses.back().malformed;
            return true;
        case Frame::Row:
            if (rowEntries_ < 3)
                row_[rowEntries_] = kind == Scalar::Number ? value : std::nan("");
            ++rowEntries_;
            return true;
        case Frame::Skip:
            return true;
        }
        return true;
    }

    bool topValue(Scalar kind, double value, const std::string* text) {
        if (key_ == "format") {
            if (kind == Scalar::String)
                format = *text;
            else
                format = std::string();
        } else if (key_ == "scale") {
            numberKey(kind, value, scale, scaleBad);
        } else if (key_ == "g") {
            numberKey(kind, value, gravity, gravityBad);
        } else if (key_ == "rate_hz") {
            numberKey(kind, value, rate, rateBad);
        } else if (key_ == "device") {
            if (kind != Scalar::String)
                return failWith("\"device\" must be a string");
            device = *text;
        } else if (key_ == "poses") {
            return failWith("\"poses\" must be an array");
        }
        return true;
    }

    static void numberKey(Scalar kind, double value, std::optional<double>& out, bool& bad) {
        bad = !(kind == Scalar::Number && std::isfinite(value) && value > 0);
        out = value;
    }

    bool open(bool array) {
        if (frames_.empty()) {
            sawRoot_ = true;
            if (array)
                return failWith("not a JSON object");
            frames_.push_back(Frame::Top);
            return true;
        }
        switch (frames_.back()) {
        case Frame::Top:
            if (key_ == "poses") {
                if (!array)
                    return failWith("\"poses\" must be an array");
                sawPoses = true;
                frames_.push_back(Frame::Poses);
                return true;
            }
            if (key_ == "format" || key_ == "scale" || key_ == "g" || key_ == "rate_hz" ||
                key_ == "device")
                return topValue(Scalar::Other, 0, nullptr) && push(Frame::Skip);
            return push(Frame::Skip);
        case Frame::Poses:
            if (array)
                return failWith(fmt::format("pose {} is not an object", poses.size() + 1));
            if (poses.size() >= kMaxCapturePoses)
                return failWith(fmt::format("more than {} poses: a calibration capture has "
                                            "tens; split the file",
                                            kMaxCapturePoses));
            poses.emplace_back();
            samplesSeen_ = false;
            key_.clear();
            return push(Frame::Pose);
        case Frame::Pose:
            if (key_ == "samples") {
                if (!array)
                    return failWith(
                        fmt::format("pose {}: \"samples\" must be an array", poseNumber()));
                samplesSeen_ = true;
                return push(Frame::Samples);
            }
            if (key_ == "label")
                return failWith(fmt::format("pose {}: \"label\" must be a string", poseNumber()));
            if (key_ == "temperature_c")
                return badTemperature();
            return push(Frame::Skip);
        case Frame::Samples:
            if (!array) {
                ++poses.back().malformed;
                return push(Frame::Skip);
            }
            rowEntries_ = 0;
            rowNested_ = false;
            return push(Frame::Row);
        case Frame::Row:
            rowNested_ = true;
            return push(Frame::Skip);
        case Frame::Skip:
            return push(Frame::Skip);
        }
        return true;
    }

    bool push(Frame frame) {
        frames_.push_back(frame);
        return true;
    }

    bool close() {
        const Frame frame = frames_.back();
        frames_.pop_back();
        if (frame == Frame::Row) {
            RawPose& pose = poses.back();
            if (rowEntries_ != 3 || rowNested_) {
                ++pose.malformed;
                return true;
            }
            if (pose.counts.size() >= kMaxPoseSamples)
                return failWith(fmt::format("pose {} has more than {} samples: a pose needs "
                                            "seconds of data, not minutes; split the capture",
                                            poseNumber(), kMaxPoseSamples));
            if (samples_ >= kMaxCaptureSamples)
                return failWith(fmt::format("more than {} samples: a calibration capture needs "
                                            "seconds of data per pose; split the file",
                                            kMaxCaptureSamples));
            ++samples_;
            pose.counts.push_back(row_);
        } else if (frame == Frame::Pose) {
            // An empty "samples" array is a pose like one whose rows were all
            // dropped: screening rejects that pose, and the file is kept (and
            // whatever this reader accepts, formatCaptureJson writes back).
            if (!samplesSeen_)
                return failWith(fmt::format("pose {}: \"samples\" must be an array", poseNumber()));
        } else if (frame == Frame::Skip && !frames_.empty() && frames_.back() == Frame::Samples) {
            // An object in place of a row was counted when it opened.
        }
        return true;
    }

    size_t size_;
    std::function<std::string(size_t)> where_;
    size_t samples_ = 0;
    std::string error_;
    std::vector<Frame> frames_;
    std::string key_;
    bool sawRoot_ = false;
    bool samplesSeen_ = false;
    std::array<double, 3> row_{};
    size_t rowEntries_ = 0;
    bool rowNested_ = false;
};

// Integral counts are written as integers: the file stays compact and reads
// back bit-identical; anything else (NaN, fractions) as what it is.
json countValue(double value) {
    if (!std::isfinite(value))
        return nullptr;
    if (value == std::trunc(value) && std::abs(value) < 1e15)
        return static_cast<int64_t>(value);
    return value;
}

} // namespace

constexpr EnumName<CaptureUnits> kCaptureUnitsNames[] = {{CaptureUnits::Counts, "counts"},
                                                         {CaptureUnits::G, "g"},
                                                         {CaptureUnits::MetresPerSecond2, "m/s2"}};

const char* captureUnitsName(CaptureUnits units) {
    return enumName(kCaptureUnitsNames, units);
}

std::optional<CaptureUnits> parseCaptureUnits(std::string_view name) {
    if (name == "m/s^2")
        return CaptureUnits::MetresPerSecond2;
    return enumFromName(kCaptureUnitsNames, name);
}

namespace {

// What the reader gathered, checked and made a capture.
Result<Capture> captureFrom(CaptureReader& reader) {
    if (!reader.sawRoot())
        return fail(-EINVAL, "Failed to parse capture: not a JSON object");

    if (!reader.format)
        return fail(-EINVAL, "Failed to parse capture: missing \"format\"");
    if (*reader.format != kCaptureFormat)
        return fail(-EINVAL, fmt::format("Failed to parse capture: format \"{}\" is not \"{}\"",
                                         *reader.format, kCaptureFormat));
    if (!reader.scale)
        return fail(-EINVAL, "Failed to parse capture: missing \"scale\"");
    if (reader.scaleBad)
        return fail(-EINVAL, "Failed to parse capture: \"scale\" must be a positive number");
    if (reader.gravityBad)
        return fail(-EINVAL, "Failed to parse capture: \"g\" must be a positive number");
    if (reader.rateBad)
        return fail(-EINVAL, "Failed to parse capture: \"rate_hz\" must be a positive number");
    if (!reader.sawPoses)
        return fail(-EINVAL, "Failed to parse capture: \"poses\" must be an array");
    if (reader.poses.empty())
        return fail(-EINVAL, "Failed to parse capture: no poses");

    Capture capture;
    capture.scale = *reader.scale;
    capture.gravity = reader.gravity;
    capture.rateHz = reader.rate.value_or(0);
    capture.device = reader.device.value_or(std::string());
    capture.poses = std::move(reader.poses);
    return capture;
}

struct FileCloser {
    void operator()(std::FILE* file) const { std::fclose(file); }
};

} // namespace

Result<Capture> parseCaptureJson(std::string_view text) {
    CaptureReader reader(text.size(), [text](size_t offset) { return whereIs(text, offset); });
    if (!json::sax_parse(text.begin(), text.end(), &reader))
        return fail(-EINVAL, "Failed to parse capture: " + reader.error());
    return captureFrom(reader);
}

Result<Capture> readCaptureJson(int fd, const std::string& path) {
    struct stat st {};
    if (::fstat(fd, &st) < 0)
        return fail(-errno, fmt::format("Failed to read {}: {}", path, std::strerror(errno)));
    // A stdio stream of its own (fclose closes the duplicate, not `fd`),
    // buffered: nlohmann reads it a character at a time.
    const int copy = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
    std::unique_ptr<std::FILE, FileCloser> file(copy >= 0 ? ::fdopen(copy, "r") : nullptr);
    if (!file) {
        const int error = errno;
        if (copy >= 0)
            ::close(copy);
        return fail(-error, fmt::format("Failed to read {}: {}", path, std::strerror(error)));
    }
    if (::lseek(copy, 0, SEEK_SET) < 0)
        return fail(-errno, fmt::format("Failed to read {}: {}", path, std::strerror(errno)));
    CaptureReader reader(static_cast<size_t>(st.st_size),
                         [fd](size_t offset) { return whereIsInFile(fd, offset); });
    if (!json::sax_parse(file.get(), &reader)) {
        if (std::ferror(file.get()))
            return fail(-EIO, "Failed to read " + path);
        return fail(-EINVAL, "Failed to parse capture: " + reader.error());
    }
    return captureFrom(reader);
}

std::string formatCaptureJson(const Capture& capture) {
    json doc = json::object();
    doc["format"] = kCaptureFormat;
    doc["scale"] = capture.scale;
    setIfPresent(doc, "g", capture.gravity);
    if (capture.rateHz > 0)
        doc["rate_hz"] = capture.rateHz;
    if (!capture.device.empty())
        doc["device"] = capture.device;
    json poses = json::array();
    for (const RawPose& pose : capture.poses) {
        json samples = json::array();
        for (const auto& c : pose.counts)
            samples.push_back(json::array({countValue(c[0]), countValue(c[1]), countValue(c[2])}));
        json entry{{"label", pose.label}};
        setIfPresent(entry, "temperature_c", pose.temperatureC);
        entry["samples"] = std::move(samples);
        poses.push_back(std::move(entry));
    }
    doc["poses"] = std::move(poses);
    return doc.dump() + "\n";
}

} // namespace accel
