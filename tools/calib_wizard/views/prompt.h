// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <optional>
#include <string>

namespace accel::cli {

/*
 * Asks the person a yes/no question without touching stdout, which may be
 * the JSON a script reads (`run --json > file`).
 *
 * With a terminal on stdin the question goes to /dev/tty and one key press
 * answers it; otherwise it goes to stderr and a line on stdin answers it (a
 * script can pipe "y").  A preset answer (--yes/--no) is returned at once.
 * End of input, an interrupt or anything but y/Y is "no"; with `enterIsYes`
 * (a "[Y/n]" question) Enter, or an empty line, is "yes" too.
 */
bool askYesNo(const std::string& question, std::optional<bool> preset = std::nullopt,
              bool enterIsYes = false);

/*
 * Asks the person at the terminal for a line (edited and echoed by the
 * terminal, at most `maxLength` bytes kept), on /dev/tty like askYesNo.
 * nullopt without a terminal on stdin, at end of input or on an interrupt:
 * a question of this kind is only for a person.
 */
std::optional<std::string> askLine(const std::string& question, size_t maxLength = 128);

} // namespace accel::cli
