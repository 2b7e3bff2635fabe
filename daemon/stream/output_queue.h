// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace accel::stream {

// Bytes waiting to be written to one client, oldest first.
class OutputQueue {
public:
    size_t size() const { return data_.size() - head_; }
    bool empty() const { return size() == 0; }
    std::string_view pending() const { return std::string_view(data_).substr(head_); }
    size_t capacity() const { return data_.capacity(); }

    // Appending goes straight into the buffer, no temporaries.
    std::string& tail() { return data_; }

    void consume(size_t bytes) {
        head_ += bytes;
        if (head_ == data_.size()) {
            data_.clear();
            head_ = 0;
            // A burst may have grown the buffer; do not keep it per idle client.
            if (data_.capacity() > kKeepCapacity)
                std::string().swap(data_);
        } else if (head_ >= kCompactAt && head_ >= data_.size() / 2) {
            // Moves at most as many bytes as were sent since the last
            // compaction, and keeps the buffer within twice what is pending,
            // for a client that never quite catches up.
            data_.erase(0, head_);
            head_ = 0;
        }
    }

private:
    static constexpr size_t kKeepCapacity = 16 * 1024;
    static constexpr size_t kCompactAt = 4096;
    std::string data_;
    size_t head_ = 0;
};

} // namespace accel::stream
