// SPDX-License-Identifier: LGPL-2.1-or-later
#include "terminal.h"

#include <csignal>
#include <cstdio>

#include <poll.h>
#include <unistd.h>

#include "base/text_escape.h"

namespace accel::cli {

namespace {

volatile std::sig_atomic_t interruptedFlag = 0;

extern "C" void onInterrupt(int) {
    interruptedFlag = 1;
}

} // namespace

bool stdoutIsTerminal() {
    return isatty(STDOUT_FILENO) == 1;
}

bool stdinIsTerminal() {
    return isatty(STDIN_FILENO) == 1;
}

KeyboardMode::KeyboardMode() {
    if (!stdinIsTerminal() || tcgetattr(STDIN_FILENO, &saved_) < 0)
        return;
    struct termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
}

KeyboardMode::~KeyboardMode() {
    if (active_)
        tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
}

std::optional<char> readKey() {
    struct pollfd pfd {
        STDIN_FILENO, POLLIN, 0
    };
    if (poll(&pfd, 1, 0) <= 0 || !(pfd.revents & (POLLIN | POLLHUP)))
        return std::nullopt;
    char c = 0;
    ssize_t n = read(STDIN_FILENO, &c, 1);
    if (n == 0)
        return '\x04';
    if (n < 0)
        return std::nullopt;
    return c;
}

void redrawScreen(const std::vector<std::string>& lines) {
    // Home the cursor and clear below it: one write per frame, no flicker.
    std::string frame = "\033[H\033[J";
    for (const std::string& line : lines) {
        // The lines carry the daemon's and the files' text: only this frame's
        // own sequences may drive the terminal.
        frame += escapeControl(line);
        frame += '\n';
    }
    std::fwrite(frame.data(), 1, frame.size(), stdout);
    std::fflush(stdout);
}

void installInterruptHandler() {
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

bool interrupted() {
    return interruptedFlag != 0;
}

} // namespace accel::cli
