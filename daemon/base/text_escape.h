// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>

namespace accel {

/*
 * Untrusted text made safe to print: control characters (C0 including
 * newline and tab, DEL, and the C1 range U+0080-U+009F encoded in UTF-8)
 * become visible escapes ("\n", "\t", "\x1b", "\u009b"), so that a label,
 * an id or a file's text can neither move the cursor, recolour or retitle a
 * terminal, nor forge a log line.  Everything else, including UTF-8 text and
 * invalid bytes, is left as it is.  Text without control characters comes
 * back unchanged.
 */
std::string escapeControl(std::string_view text);

// True when escapeControl() would change the text.
bool hasControl(std::string_view text);

} // namespace accel
