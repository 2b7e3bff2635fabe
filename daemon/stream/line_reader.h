// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace accel::stream {

/*
 * Splits a client's byte stream into command lines, holding at most
 * `maxLine` bytes of an unfinished line.  A longer line is reported once and
 * then skipped up to its newline, so a client sending a megabyte (or an
 * endless stream without newlines) costs a bounded buffer, and the client
 * may go on with its next line.
 */
class LineReader {
public:
    explicit LineReader(size_t maxLine) : maxLine_(maxLine) {}

    // onLine(std::string_view line) gets each complete line without its
    // '\n'; onOverlong() is called once per line longer than maxLine.
    template <typename OnLine, typename OnOverlong>
    void feed(std::string_view bytes, OnLine&& onLine, OnOverlong&& onOverlong) {
        while (!bytes.empty()) {
            const size_t newline = bytes.find('\n');
            if (newline == std::string_view::npos) {
                if (discarding_)
                    return;
                if (partial_.size() + bytes.size() > maxLine_) {
                    startDiscarding();
                    onOverlong();
                    return;
                }
                partial_.append(bytes);
                return;
            }
            const std::string_view chunk = bytes.substr(0, newline);
            bytes.remove_prefix(newline + 1);
            if (discarding_) {
                discarding_ = false;
                continue;
            }
            if (partial_.size() + chunk.size() > maxLine_) {
                partial_.clear();
                onOverlong();
                continue;
            }
            if (partial_.empty()) {
                onLine(chunk);
            } else {
                partial_.append(chunk);
                onLine(std::string_view(partial_));
                partial_.clear();
            }
        }
    }

    size_t buffered() const { return partial_.size(); }

private:
    void startDiscarding() {
        partial_.clear();
        discarding_ = true;
    }

    size_t maxLine_;
    std::string partial_;
    bool discarding_ = false;
};

} // namespace accel::stream
