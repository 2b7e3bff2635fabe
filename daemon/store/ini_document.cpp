// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/ini_document.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>

#include <fmt/core.h>
#include <ini.h>

namespace accel {

namespace {

// Longest line we accept.  inih's own buffer (ini_max_line, 200 by default)
// would silently split a longer line in two; we refuse it instead.
constexpr size_t kMaxLine = 190;

struct ParseState {
    std::string_view rest;
    unsigned line = 0;
    unsigned tooLongLine = 0;
    bool outOfMemory = false;
    std::vector<IniEntry> entries;
};

// fgets() for a string: inih calls it once per line, so counting calls here
// gives the line number of the entry the handler sees next.
char* readLine(char* buffer, int size, void* user) noexcept {
    auto* state = static_cast<ParseState*>(user);
    if (state->rest.empty())
        return nullptr;
    ++state->line;
    // inih reads an indented line as the continuation of the previous value
    // (ini_allow_multiline, a process-wide switch we leave alone); people
    // indent for looks, so indentation is dropped before inih sees it.
    size_t indent = state->rest.find_first_not_of(" \t");
    if (indent != std::string_view::npos && state->rest[indent] != '\n')
        state->rest.remove_prefix(indent);
    size_t end = state->rest.find('\n');
    size_t length = end == std::string_view::npos ? state->rest.size() : end + 1;
    size_t room = static_cast<size_t>(size) - 1;
    size_t copied = std::min(length, room);
    if (length > std::min(room, kMaxLine + 1) && state->tooLongLine == 0)
        state->tooLongLine = state->line;
    std::memcpy(buffer, state->rest.data(), copied);
    buffer[copied] = '\0';
    state->rest.remove_prefix(length);
    return buffer;
}

int addEntry(void* user, const char* section, const char* name, const char* value) noexcept {
    auto* state = static_cast<ParseState*>(user);
    if (!name)
        return 1;
    try {
        state->entries.push_back(
            IniEntry{section ? section : "", name, value ? value : "", state->line});
    } catch (const std::bad_alloc&) {
        state->outOfMemory = true;
        return 0;
    }
    return 1;
}

} // namespace

Result<std::vector<IniEntry>> parseIni(std::string_view text) {
    if (auto nul = text.find('\0'); nul != std::string_view::npos) {
        auto line = 1 + std::count(text.begin(), text.begin() + static_cast<ptrdiff_t>(nul), '\n');
        return fail(-EBADMSG, fmt::format("line {}: NUL byte in text", line));
    }
    ParseState state;
    state.rest = text;
    int errorLine = ini_parse_stream(readLine, &state, addEntry, &state);
    if (state.outOfMemory)
        return fail(-ENOMEM, "out of memory");
    if (state.tooLongLine != 0 && (errorLine <= 0 || state.tooLongLine <= unsigned(errorLine)))
        return fail(-EBADMSG,
                    fmt::format("line {}: longer than {} characters", state.tooLongLine, kMaxLine));
    if (errorLine > 0)
        return fail(
            -EBADMSG,
            fmt::format("line {}: expected 'key = value', '[section]' or a comment", errorLine));
    if (errorLine < 0)
        return fail(-ENOMEM, "out of memory");
    return std::move(state.entries);
}

std::vector<std::string_view> splitWords(std::string_view value) {
    std::vector<std::string_view> words;
    size_t pos = 0;
    while ((pos = value.find_first_not_of(" \t", pos)) != std::string_view::npos) {
        size_t end = value.find_first_of(" \t", pos);
        words.push_back(value.substr(pos, end - pos));
        pos = end;
    }
    return words;
}

} // namespace accel
