// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/prompt.h"

#include <cerrno>
#include <cstdio>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "views/terminal.h"

namespace accel::cli {

namespace {

// Writes all of text, waiting for a non-blocking fd to take it.
void writeAll(int fd, const std::string& text) {
    size_t done = 0;
    while (done < text.size()) {
        ssize_t n = write(fd, text.data() + done, text.size() - done);
        if (n > 0) {
            done += static_cast<size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0 && errno == EAGAIN) {
            struct pollfd pfd {
                fd, POLLOUT, 0
            };
            if (poll(&pfd, 1, 1000) > 0)
                continue;
        }
        return; // the terminal went away: nobody to ask
    }
}

// Reads one byte, waiting in short steps so that Ctrl-C is noticed.
std::optional<char> readByte(int fd) {
    for (;;) {
        struct pollfd pfd {
            fd, POLLIN, 0
        };
        int ready = poll(&pfd, 1, 250);
        if (interrupted())
            return std::nullopt;
        if (ready < 0 && errno != EINTR)
            return std::nullopt;
        if (ready <= 0 || !(pfd.revents & (POLLIN | POLLHUP | POLLERR)))
            continue;
        char c = 0;
        ssize_t n = read(fd, &c, 1);
        if (n == 1)
            return c;
        if (n < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        return std::nullopt; // end of input or an error
    }
}

bool isYes(const std::string& answer, bool enterIsYes) {
    if (answer.empty() || answer[0] == '\n' || answer[0] == '\r')
        return enterIsYes;
    return answer[0] == 'y' || answer[0] == 'Y';
}

// The person at the terminal: one key, no Enter, nothing echoed to stdout.
std::optional<bool> askTerminal(const std::string& question, bool enterIsYes) {
    if (!stdinIsTerminal())
        return std::nullopt;
    // O_NOCTTY: asking must not make this terminal ours; O_NONBLOCK: a
    // terminal that does not answer must not hang the open.
    int fd = open("/dev/tty", O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0)
        return std::nullopt;
    struct termios saved {};
    bool raw = false;
    if (tcgetattr(fd, &saved) == 0) {
        struct termios mode = saved;
        mode.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
        mode.c_cc[VMIN] = 1;
        mode.c_cc[VTIME] = 0;
        raw = tcsetattr(fd, TCSANOW, &mode) == 0;
    }
    // Keys pressed before the question must not answer it.
    tcflush(fd, TCIFLUSH);
    writeAll(fd, question);
    std::optional<char> key = readByte(fd);
    writeAll(fd, "\n");
    if (raw)
        tcsetattr(fd, TCSANOW, &saved);
    close(fd);
    return key && isYes(std::string(1, *key), enterIsYes);
}

} // namespace

std::optional<std::string> askLine(const std::string& question, size_t maxLength) {
    if (!stdinIsTerminal())
        return std::nullopt;
    int fd = open("/dev/tty", O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0)
        return std::nullopt;
    tcflush(fd, TCIFLUSH);
    writeAll(fd, question);
    std::string line;
    std::optional<char> c;
    while ((c = readByte(fd)) && *c != '\n' && *c != '\r')
        if (line.size() < maxLength)
            line += *c;
    if (!c)
        writeAll(fd, "\n");
    close(fd);
    if (!c)
        return std::nullopt;
    return line;
}

bool askYesNo(const std::string& question, std::optional<bool> preset, bool enterIsYes) {
    if (preset)
        return *preset;
    if (auto answer = askTerminal(question, enterIsYes))
        return *answer;
    // No terminal: the question on stderr, a line on stdin.
    std::fputs(question.c_str(), stderr);
    std::fflush(stderr);
    std::string answer;
    bool ended = true; // end of input before a line: no answer, "no"
    while (std::optional<char> c = readByte(STDIN_FILENO)) {
        if (*c == '\n' || *c == '\r') {
            ended = false;
            break;
        }
        if (answer.size() < 64)
            answer += *c;
    }
    std::fputs("\n", stderr);
    return !(ended && answer.empty()) && isYes(answer, enterIsYes);
}

} // namespace accel::cli
