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

// The size of the terminal on stdout (TIOCGWINSZ), if it is one and says.
struct TerminalSize {
    unsigned columns = 80;
    unsigned rows = 24;
};
std::optional<TerminalSize> terminalSize();

// True once after the terminal was resized (SIGWINCH, installed by
// installInterruptHandler()).
bool takeResized();

// Cursor movement only on a terminal that can do it: not TERM=dumb (or no
// TERM at all), not a pipe or a file.
bool cursorControl();
// Colour only where cursor control works and NO_COLOR (no-color.org) is unset.
bool colourWanted();

// Breaks text into lines of at most `width` columns at spaces, keeping the
// leading indent on every continuation.  A word longer than a line is the
// only thing ever split.
std::vector<std::string> wrapText(const std::string& text, unsigned width);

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

// Replaces the whole screen with these lines (terminal output only): drawn
// from the top-left corner, each line cleared to its end, nothing scrolled
// as long as there are fewer lines than rows.
void redrawScreen(const std::vector<std::string>& lines);

// SIGINT/SIGTERM set a flag instead of killing the program, so that the
// wizard can cancel its session and restore the terminal.
void installInterruptHandler();
bool interrupted();

} // namespace accel::cli
