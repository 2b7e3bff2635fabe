// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/library_stderr.h"

#include <cerrno>
#include <string>

#include <unistd.h>

namespace accel {

namespace {

constexpr size_t kMaxLine = 4096;

struct Prioritizer {
    int fd;
    std::string pending;
    bool owned = true; // deleted by cookieClose

    void writeAll(const std::string& text) const {
        const char* data = text.data();
        size_t left = text.size();
        while (left > 0) {
            const ssize_t n = ::write(fd, data, left);
            if (n < 0) {
                if (errno == EINTR)
                    continue;
                return; // nowhere left to report it
            }
            data += n;
            left -= size_t(n);
        }
    }

    void emit(std::string_view line) const {
        std::string out;
        out.reserve(line.size() + 4);
        const bool prefixed = line.size() >= 3 && line[0] == '<' && line[1] >= '0' &&
                              line[1] <= '7' && line[2] == '>';
        if (!prefixed) {
            out += '<';
            out += char('0' + libraryLinePriority(line));
            out += '>';
        }
        out += line;
        out += '\n';
        writeAll(out);
    }

    void flushLines() {
        size_t start = 0;
        for (;;) {
            const size_t nl = pending.find('\n', start);
            if (nl == std::string::npos)
                break;
            emit(std::string_view(pending).substr(start, nl - start));
            start = nl + 1;
        }
        pending.erase(0, start);
        while (pending.size() >= kMaxLine) {
            emit(std::string_view(pending).substr(0, kMaxLine));
            pending.erase(0, kMaxLine);
        }
    }
};

ssize_t cookieWrite(void* cookie, const char* data, size_t size) {
    auto* self = static_cast<Prioritizer*>(cookie);
    try {
        self->pending.append(data, size);
        self->flushLines();
    } catch (...) {
        // Out of memory while logging: drop it, never throw into libc.
        self->pending.clear();
    }
    return ssize_t(size);
}

int cookieClose(void* cookie) {
    auto* self = static_cast<Prioritizer*>(cookie);
    if (!self->pending.empty())
        self->emit(self->pending);
    if (self->owned)
        delete self;
    return 0;
}

bool startsWith(std::string_view line, std::string_view word) {
    return line.substr(0, word.size()) == word;
}

} // namespace

int libraryLinePriority(std::string_view line) {
    if (startsWith(line, "ERROR:"))
        return 3;
    if (startsWith(line, "WARNING:"))
        return 4;
    if (startsWith(line, "INFO:"))
        return 6;
    if (startsWith(line, "DEBUG:"))
        return 7;
    return 4;
}

namespace {

FILE* openCookieStream(Prioritizer* prioritizer) {
    cookie_io_functions_t functions{};
    functions.write = cookieWrite;
    functions.close = cookieClose;
    FILE* stream = fopencookie(prioritizer, "w", functions);
    if (stream)
        setvbuf(stream, nullptr, _IONBF, 0);
    return stream;
}

} // namespace

FILE* openPrioritizingStream(int fd) {
    auto* prioritizer = new Prioritizer{fd, {}};
    FILE* stream = openCookieStream(prioritizer);
    if (!stream)
        delete prioritizer;
    return stream;
}

void prioritizeLibraryStderr() {
    if (isatty(STDERR_FILENO) == 1)
        return; // a person reading: no prefixes, as in our own log
    // The new stderr lives as long as the process, so its state is static:
    // nothing to free at exit, and nothing LeakSanitizer must be told about
    // (glibc never closes stderr, so a heap cookie would be reported).
    static Prioritizer prioritizer{STDERR_FILENO, {}, false};
    if (FILE* stream = openCookieStream(&prioritizer))
        stderr = stream; // the old stream stays open: fd 2 is still ours
}

} // namespace accel
