// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <termios.h>

namespace accel::cli {

// True when stdout is a terminal: only then does calib-wizard redraw the
// screen; on a pipe or a file it prints plain lines.
bool stdoutIsTerminal();
bool stdinIsTerminal();

/*
 * Single key presses on a terminal stdin (no line buffering, no echo) for
 * as long as the object lives; the terminal is restored on destruction.
 * Ctrl-C still raises SIGINT.  On a non-terminal stdin it does nothing.
 */
class KeyboardMode {
public:
    KeyboardMode();
    ~KeyboardMode();
    KeyboardMode(const KeyboardMode&) = delete;
    KeyboardMode& operator=(const KeyboardMode&) = delete;

    bool active() const { return active_; }

private:
    bool active_ = false;
    struct termios saved_ {};
};

// Reads what is pending on stdin without blocking.  An empty optional means
// nothing pending; end of input is reported as '\x04'.
std::optional<char> readKey();

// Replaces the whole screen with these lines (terminal output only).
void redrawScreen(const std::vector<std::string>& lines);

// SIGINT/SIGTERM set a flag instead of killing the program, so that the
// wizard can cancel its session and restore the terminal.
void installInterruptHandler();
bool interrupted();

} // namespace accel::cli
