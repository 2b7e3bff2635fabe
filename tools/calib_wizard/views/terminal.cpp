// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/terminal.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "base/text_escape.h"

namespace accel::cli {

namespace {

volatile std::sig_atomic_t interruptedFlag = 0;
volatile std::sig_atomic_t resizedFlag = 0;

extern "C" void onInterrupt(int) {
    interruptedFlag = 1;
}

extern "C" void onResize(int) {
    resizedFlag = 1;
}

// Display width of UTF-8 text, counting code points (the wizard prints no
// wide characters of its own).
size_t columnsOf(const std::string& text) {
    size_t n = 0;
    for (unsigned char c : text)
        n += (c & 0xC0) != 0x80;
    return n;
}

} // namespace

bool stdoutIsTerminal() {
    return isatty(STDOUT_FILENO) == 1;
}

bool stdinIsTerminal() {
    return isatty(STDIN_FILENO) == 1;
}

std::optional<TerminalSize> terminalSize() {
    struct winsize size {};
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) < 0 || size.ws_col == 0 || size.ws_row == 0)
        return std::nullopt;
    return TerminalSize{size.ws_col, size.ws_row};
}

bool takeResized() {
    if (!resizedFlag)
        return false;
    resizedFlag = 0;
    return true;
}

bool cursorControl() {
    const char* term = std::getenv("TERM");
    return stdoutIsTerminal() && term && *term && std::strcmp(term, "dumb") != 0;
}

bool colourWanted() {
    const char* noColour = std::getenv("NO_COLOR");
    return cursorControl() && !(noColour && *noColour);
}

std::vector<std::string> wrapText(const std::string& text, unsigned width) {
    size_t indent = text.find_first_not_of(' ');
    if (indent == std::string::npos || columnsOf(text) <= width)
        return {text};
    // An indent that leaves no room is dropped rather than kept.
    if (indent + 10 > width)
        indent = 0;
    const std::string prefix(indent, ' ');
    std::vector<std::string> lines;
    std::string line = prefix;
    size_t pos = text.find_first_not_of(' ');
    while (pos < text.size()) {
        size_t end = text.find(' ', pos);
        // A vector "(+0.707, +0.000, +0.707)" is one word, and stays with
        // the word before it ("along (...)"): scripts read them together.
        auto group = [&](size_t open) {
            size_t close = text.find(')', open);
            return close == std::string::npos ? std::string::npos : text.find(' ', close);
        };
        if (text[pos] == '(')
            end = group(pos);
        while (end != std::string::npos && end + 1 < text.size() && text[end + 1] == '(')
            end = group(end + 1);
        if (end == std::string::npos)
            end = text.size();
        std::string word = text.substr(pos, end - pos);
        pos = text.find_first_not_of(' ', end);
        if (pos == std::string::npos)
            pos = text.size();
        bool empty = line.size() == prefix.size();
        size_t needed = columnsOf(line) + (empty ? 0 : 1) + columnsOf(word);
        if (needed <= width) {
            line += (empty ? "" : " ") + word;
            continue;
        }
        if (!empty) {
            lines.push_back(line);
            line = prefix;
        }
        // Only a word wider than the line itself is split.
        while (prefix.size() + columnsOf(word) > width) {
            size_t take = width - prefix.size(), bytes = 0, cols = 0;
            while (bytes < word.size() && cols < take) {
                ++bytes;
                while (bytes < word.size() &&
                       (static_cast<unsigned char>(word[bytes]) & 0xC0) == 0x80)
                    ++bytes;
                ++cols;
            }
            lines.push_back(prefix + word.substr(0, bytes));
            word.erase(0, bytes);
        }
        line += word;
    }
    if (line.size() > prefix.size())
        lines.push_back(line);
    return lines;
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
    // Home the cursor, overwrite each line and clear its rest, then clear
    // below: one write per frame, no flicker.  renderScreen() leaves a row
    // free, so that the newline after the last line never scrolls.
    std::string frame = "\033[H";
    for (const std::string& line : lines) {
        // renderScreen() escaped the daemon's and the files' text: the only
        // sequences here are its own colours and this frame's.
        frame += line;
        frame += "\033[K\n";
    }
    frame += "\033[J";
    std::fwrite(frame.data(), 1, frame.size(), stdout);
    std::fflush(stdout);
}

void installInterruptHandler() {
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    struct sigaction resize {};
    resize.sa_handler = onResize;
    sigemptyset(&resize.sa_mask);
    resize.sa_flags = SA_RESTART;
    sigaction(SIGWINCH, &resize, nullptr);
}

bool interrupted() {
    return interruptedFlag != 0;
}

} // namespace accel::cli
