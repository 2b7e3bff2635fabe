// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Wizard.Start's a{sv} options.  The input is decoded into an option map the
 * way sd-bus would hand it over: a sequence of (key, signature, value)
 * entries, so that keys, types and values all vary.
 */
#include <cstdint>
#include <cstring>
#include <iterator>
#include <string>
#include <string_view>

#include "bus/start_options.h"

namespace {

class Reader {
public:
    Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
    bool empty() const { return pos_ >= size_; }
    uint8_t byte() { return empty() ? 0 : data_[pos_++]; }
    std::string text() {
        const size_t length = byte() % 16;
        std::string out;
        while (out.size() < length && !empty())
            out += static_cast<char>(byte());
        return out;
    }
    template <typename T>
    T number() {
        T value{};
        uint8_t bytes[sizeof(T)] = {};
        for (auto& b : bytes)
            b = byte();
        std::memcpy(&value, bytes, sizeof(T));
        return value;
    }

private:
    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
};

// Mostly real keys, so that the fuzzer reaches the validation of each.
const char* const kKeys[] = {"poses", "seconds", "g", "latitude", "altitude", "auto", "order"};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Reader in(data, size);
    accel::OptionMap options;
    while (!in.empty() && options.size() < 8) {
        const uint8_t pick = in.byte();
        std::string key = pick < 200 ? kKeys[pick % std::size(kKeys)] : in.text();
        accel::OptionValue value;
        switch (in.byte() % 7) {
        case 0:
            value.signature = "b";
            value.value = bool(in.byte() & 1);
            break;
        case 1:
            value.signature = "x";
            value.value = in.number<int64_t>();
            break;
        case 2:
            value.signature = "u";
            value.value = uint64_t(in.number<uint32_t>());
            break;
        case 3:
            value.signature = "t";
            value.value = in.number<uint64_t>();
            break;
        case 4:
            value.signature = "d";
            value.value = in.number<double>();
            break;
        case 5:
            value.signature = "s";
            value.value = in.text();
            break;
        default:
            value.signature = "av";
            break;
        }
        options[key] = value;
    }
    (void)accel::parseStartOptions(options);
    return 0;
}
