// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdio>
#include <string_view>

namespace accel {

/*
 * libiio reports some problems itself, with fprintf(stderr, ...) and no
 * syslog prefix ("WARNING: High-speed mode not enabled", "ERROR: Error
 * during channel[N] disable: ..."), so journald filed them at the unit's
 * default priority.  These give them one.
 *
 * The design: the C library's `stderr` stream, which libiio prints through,
 * is replaced by a stream (fopencookie) that writes each complete line to
 * the same fd 2 with a "<N>" prefix taken from the line's own "ERROR:" /
 * "WARNING:" / "DEBUG:" word.  Everything else keeps writing fd 2 directly:
 * our log (already prefixed), sanitizer reports and libc's fatal messages.
 * So nothing goes through a pipe, a thread or a helper process that could
 * hold lines back, reorder them against ours or lose them when the process
 * dies, and there is no new fd, no new wake-up.
 */

// The syslog priority (0-7) of an unprefixed line a library wrote.
// "ERROR:" -> 3, "WARNING:" -> 4, "INFO:" -> 6, "DEBUG:" -> 7, anything
// else 4: a library writes to stderr to report a problem.
int libraryLinePriority(std::string_view line);

// A stream that writes every line to `fd` as "<N>line\n" (lines that
// already start with "<N>" unchanged).  Unbuffered: each line is one
// write(2) as soon as its newline arrives; a line longer than 4 KiB is
// split; what is left without a newline goes out at fclose().
FILE* openPrioritizingStream(int fd);

// Where stderr is not a terminal (the journal, a log file): points the C
// library's `stderr` at openPrioritizingStream(STDERR_FILENO).
void prioritizeLibraryStderr();

} // namespace accel
