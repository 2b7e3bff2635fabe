// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "capture/capture.h"
#include "capture/recording.h"

namespace accel {

namespace {

Result<std::string> readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int err = errno ? errno : EIO;
        return fail(-err, "Failed to open " + path + ": " + std::strerror(err));
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
        return fail(-EIO, "Failed to read " + path);
    return text.str();
}

// A JSON document starts with '{' (after blanks); a recording never does.
bool looksLikeJson(const std::string& text) {
    const size_t first = text.find_first_not_of(" \t\r\n");
    return first != std::string::npos && text[first] == '{';
}

} // namespace

Result<Capture> loadCaptureFile(const std::string& path, double scale) {
    const auto text = readFile(path);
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

} // namespace accel
