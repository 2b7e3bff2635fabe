// SPDX-License-Identifier: LGPL-2.1-or-later
#include "stream/protocol.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "accelcal-config.h"

namespace accel::stream {

namespace {

using Json = nlohmann::ordered_json;

// Invalid UTF-8 from a client must never turn into an exception.
std::string dump(const Json& json) {
    return json.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Whole numbers print as integers ("rate_hz":50, not 50.0).
Json number(double value) {
    if (std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 1e15)
        return static_cast<int64_t>(value);
    return value;
}

Json nullable(const std::string& text) {
    return text.empty() ? Json(nullptr) : Json(text);
}

/*
 * One ACCEL line, written straight into the batch's string
 * (resize_and_overwrite: no zero fill, no second copy).  Appending each
 * field to the std::string (a capacity check, often a strlen, and a call
 * each) was a fifth of the encoding's instructions; here a field is a copy
 * of a fixed size.  kCapacity holds the longest line there is plus the
 * slack those fixed-size copies may write past the text, so no field is
 * ever cut and nothing is written outside the string.
 */
class AccelLine {
public:
    // The longest ACCEL line: every field (raw, counts, temp_c, the gyro's) at its
    // longest text: 20 digits for seq and t_ns, 24 characters for the
    // shortest text of any double ("-2.2250738585072014e-308"), 6 for a count.
    static constexpr size_t kLongest = std::string_view(R"({"class":"ACCEL","seq":)").size() + 20 +
                                       std::string_view(R"(,"t_ns":)").size() + 20 +
                                       3 * (std::string_view(R"(,"x":)").size() + 24) +
                                       3 * (std::string_view(R"(,"raw_x":)").size() + 24) +
                                       std::string_view(R"(,"counts":[)").size() + 3 * 6 + 2 + 1 +
                                       std::string_view(R"(,"temp_c":)").size() + 24 +
                                       3 * (std::string_view(R"(,"gx":)").size() + 24) +
                                       3 * (std::string_view(R"(,"graw_x":)").size() + 24) +
                                       std::string_view(R"(,"gcounts":[)").size() + 3 * 6 + 2 + 1 +
                                       2;
    // A number's digits are copied 20 bytes at a time, whatever its length.
    static constexpr size_t kSlack = 20;
    static constexpr size_t kCapacity = kLongest + kSlack;

    // Writes at `at`, which has room for kCapacity bytes.
    explicit AccelLine(char* at) : begin_(at), end_(at) {}

    void put(std::string_view text) {
        std::memcpy(end_, text.data(), text.size());
        end_ += text.size();
    }
    void put(char c) { *end_++ = c; }

    // Decimal digits two at a time from a table: std::to_chars was an
    // eighth of the encoding (seq, t_ns and the values' integer parts).
    template <typename Integer>
    void putInteger(Integer value) {
        auto magnitude = static_cast<uint64_t>(value);
        if constexpr (std::is_signed_v<Integer>) {
            if (value < 0) {
                put('-');
                magnitude = 0 - magnitude; // also right for the most negative value
            }
        }
        putDigits(magnitude);
    }

    // Shortest round-trip text; "-0" written as "0".  Non-finite values
    // cannot come from a sensor, and JSON cannot spell them: null.
    void putDouble(double value) {
        if (!std::isfinite(value))
            return put("null");
        end_ = std::to_chars(end_, limit(), value == 0 ? 0.0 : value).ptr;
    }

    // Rounded to 1e-6 m/s^2 so that the text is short (kStandardGravity
    // prints as its six decimals, not seventeen digits): an
    // integer divided by an exact power of ten is the double nearest that
    // decimal, and its shortest round-trip text is the decimal itself.
    void putRounded(double value) {
        if (!std::isfinite(value))
            return put("null");
        const double scaled = value * kJsonScale;
        if (!(std::fabs(scaled) < 1e10))
            return putDouble(std::round(scaled) / kJsonScale);
        // std::round (half away from zero) without its libm call: below
        // 1e10 the fraction scaled - trunc(scaled) is exact in a double.
        auto micro = static_cast<int64_t>(scaled);
        if (const double fraction = scaled - double(micro); fraction >= 0.5)
            ++micro;
        else if (fraction <= -0.5)
            --micro;
        // The common case by hand: std::to_chars' shortest form was nearly
        // half of the daemon's instructions per sample (docs/benchmarks.md,
        // "wake-up").  From 0.001 to 10000 in magnitude the shortest text
        // of micro / 1e6 is its plain decimal (a decimal of at most 15
        // digits is the double nearest it, and no shorter text names that
        // double; scientific notation is never shorter there), which
        // integer digits spell exactly.  Below, and for zero, to_chars
        // decides.
        const uint64_t units = micro < 0 ? uint64_t(-micro) : uint64_t(micro);
        if (units < 1000)
            return putDouble(double(micro) / kJsonScale);
        if (micro < 0)
            put('-');
        putDigits(units / 1'000'000);
        if (unsigned fraction = unsigned(units % 1'000'000); fraction != 0) {
            char digits[7] = {'.'};
            std::memcpy(digits + 5, pair(fraction % 100), 2);
            std::memcpy(digits + 3, pair(fraction / 100 % 100), 2);
            std::memcpy(digits + 1, pair(fraction / 10000), 2);
            size_t length = 7;
            while (digits[length - 1] == '0')
                --length;
            put(std::string_view(digits, length));
        }
    }

    // The die temperature to 1e-3 degC (the register's step is 1/340
    // degC); null where the device has none.
    void putTemperature(double celsius) {
        putDouble(std::round(celsius * kTemperatureJsonScale) / kTemperatureJsonScale);
    }

    size_t size() const { return size_t(end_ - begin_); }

private:
    char* limit() { return begin_ + kLongest; }

    static const char* pair(unsigned twoDigits) { return &kDigitPairs[2 * twoDigits]; }

    void putDigits(uint64_t value) {
        // Right-aligned at 20 (18446744073709551615 is the longest), then
        // 20 bytes from the first digit: a fixed-size copy, no call.  What
        // follows the digits lands in the slack and is written over.
        char digits[40] = {};
        char* first = digits + 20;
        while (value >= 100) {
            first -= 2;
            std::memcpy(first, pair(unsigned(value % 100)), 2);
            value /= 100;
        }
        if (value >= 10) {
            first -= 2;
            std::memcpy(first, pair(unsigned(value)), 2);
        } else {
            *--first = char('0' + value);
        }
        std::memcpy(end_, first, 20);
        end_ += digits + 20 - first;
    }

    static constexpr std::array<char, 200> kDigitPairs = [] {
        std::array<char, 200> pairs{};
        for (unsigned i = 0; i < 100; ++i) {
            pairs[2 * i] = char('0' + i / 10);
            pairs[2 * i + 1] = char('0' + i % 10);
        }
        return pairs;
    }();

    char* begin_;
    char* end_;
};

// The members of an uncorrected part: its three values, then its counts
// ("raw": raw_x ... counts; "gyro_raw": graw_x ... gcounts), and that
// member null for a sensor the device lacks.
struct UncorrectedKeys {
    std::array<std::string_view, 3> values;
    std::string_view countsOpen;
    std::string_view countsNull;
};
constexpr UncorrectedKeys kAccelRawKeys = {
    {R"(,"raw_x":)", R"(,"raw_y":)", R"(,"raw_z":)"}, R"(,"counts":[)", R"(,"counts":null)"};
constexpr UncorrectedKeys kGyroRawKeys = {
    {R"(,"graw_x":)", R"(,"graw_y":)", R"(,"graw_z":)"}, R"(,"gcounts":[)", R"(,"gcounts":null)"};

// Values rounded as the corrected ones, counts exact; all null where the
// device has no such sensor (`present` false).
void putUncorrected(AccelLine& line, const UncorrectedKeys& keys, bool present,
                    const std::array<double, 3>& values, const std::array<int16_t, 3>& counts) {
    if (!present) {
        for (std::string_view key : keys.values) {
            line.put(key);
            line.put("null");
        }
        return line.put(keys.countsNull);
    }
    for (size_t axis = 0; axis < 3; ++axis) {
        line.put(keys.values[axis]);
        line.putRounded(values[axis]);
    }
    line.put(keys.countsOpen);
    for (size_t axis = 0; axis < 3; ++axis) {
        if (axis > 0)
            line.put(',');
        line.putInteger(counts[axis]);
    }
    line.put(']');
}

void encodeAccelJson(AccelLine& line, const Reading& reading, bool raw, bool temp, bool gyro,
                     bool gyroRaw) {
    static constexpr std::array<std::string_view, 3> corrected = {R"(,"x":)", R"(,"y":)",
                                                                  R"(,"z":)"};
    line.put(R"({"class":"ACCEL","seq":)");
    line.putInteger(reading.seq);
    line.put(R"(,"t_ns":)");
    line.putInteger(reading.timestampNs);
    for (size_t axis = 0; axis < 3; ++axis) {
        line.put(corrected[axis]);
        line.putRounded(reading.corrected[axis]);
    }
    if (raw)
        putUncorrected(line, kAccelRawKeys, true, reading.raw, reading.counts);
    if (temp) {
        // null where the device has no temperature (NaN).
        line.put(R"(,"temp_c":)");
        line.putTemperature(reading.temperatureC);
    }
    if (gyro || gyroRaw) {
        // rad/s to 1e-6 (a count is 1.3e-4 at +-250 deg/s); null without a gyro.
        static constexpr std::array<std::string_view, 3> rates = {R"(,"gx":)", R"(,"gy":)",
                                                                  R"(,"gz":)"};
        for (size_t axis = 0; axis < 3; ++axis) {
            line.put(rates[axis]);
            if (reading.gyro)
                line.putRounded((*reading.gyro)[axis]);
            else
                line.put("null");
        }
    }
    // After the gyro's corrected rates, as raw_x ... after x, y, z.
    if (gyroRaw)
        putUncorrected(line, kGyroRawKeys, reading.gyro.has_value(), reading.gyroRaw,
                       reading.gyroCounts);
    line.put("}\n");
}

// Little-endian on every host, whatever its byte order.
template <typename T>
void putLe(std::string& out, T value) {
    using U = std::make_unsigned_t<T>;
    auto bits = static_cast<U>(value);
    for (size_t i = 0; i < sizeof(T); ++i) {
        out.push_back(static_cast<char>(bits & 0xff));
        bits = static_cast<U>(bits >> 8);
    }
}

void putFloat(std::string& out, double value) {
    putLe(out, std::bit_cast<uint32_t>(static_cast<float>(value)));
}

// f32 x 3, i16 counts x 3, u16 pad: ACCEL_RAW's raw part, and the gyro's
// uncorrected part of types 10-13.
void putUncorrectedBinary(std::string& out, const std::array<double, 3>& values,
                          const std::array<int16_t, 3>& counts) {
    for (double value : values)
        putFloat(out, value);
    for (int16_t count : counts)
        putLe(out, count);
    putLe(out, static_cast<uint16_t>(0));
}

void putHeader(std::string& out, binary::RecordType type, size_t length) {
    out.push_back(static_cast<char>(binary::kMagic0));
    out.push_back(static_cast<char>(binary::kMagic1));
    out.push_back(static_cast<char>(binary::kVersion));
    out.push_back(static_cast<char>(type));
    putLe(out, static_cast<uint16_t>(length));
    putLe(out, static_cast<uint16_t>(0));
}

// Milliseconds to the microsecond: a period of 333 Hz is 3.003 ms.
Json latencyNumber(double ms) {
    return number(std::round(ms * 1000) / 1000);
}

// The device's state, whether it has a thermometer and a gyroscope, as
// HELLO and DEVICE both say them.
void putDeviceCondition(Json& json, const StreamInfo& info) {
    if (!info.state.empty())
        json["state"] = info.state;
    json["temperature"] = info.temperature;
    json["gyroscope"] = info.gyro;
}

// What a client asked for, as HELLO and the view lines both say it (in this
// order: the bytes are the protocol's).
void putViewChoices(Json& json, const ClientView& view) {
    json["format"] = formatName(view.format);
    json["raw"] = view.raw;
    json["temp"] = view.temp;
    json["gyro"] = view.gyroFields();
    json["gyro_raw"] = view.gyroRaw;
    json["decimation"] = view.decimation;
}

Json viewJson(const char* cls, const StreamInfo& info, const ClientView& view) {
    Json json;
    json["class"] = cls;
    json["enable"] = view.enabled;
    putViewChoices(json, view);
    json["rate_hz"] = number(info.rateHz / view.decimation);
    json["latency_ms"] = latencyNumber(view.latencyMs);
    return json;
}

CommandError badArgument(std::string_view key, std::string_view expected) {
    return {"bad-argument", fmt::format("\"{}\" must be {}", key, expected)};
}

std::expected<Command, CommandError> parseWatch(const Json& json) {
    WatchCommand watch;
    // The switches, in the order their errors are reported.
    const std::pair<const char*, std::optional<bool>*> switches[] = {{"enable", &watch.enable},
                                                                     {"raw", &watch.raw},
                                                                     {"temp", &watch.temp},
                                                                     {"gyro", &watch.gyro},
                                                                     {"gyro_raw", &watch.gyroRaw}};
    for (const auto& [key, value] : switches) {
        if (auto it = json.find(key); it != json.end()) {
            if (!it->is_boolean())
                return std::unexpected(badArgument(key, "true or false"));
            *value = it->get<bool>();
        }
    }
    if (auto it = json.find("rate_hz"); it != json.end()) {
        const double rate = it->is_number() ? it->get<double>() : -1;
        if (!std::isfinite(rate) || rate < 0)
            return std::unexpected(badArgument("rate_hz", "a number >= 0"));
        watch.rateHz = rate;
    }
    if (auto it = json.find("format"); it != json.end()) {
        if (it->is_string() && it->get_ref<const std::string&>() == "json")
            watch.format = WireFormat::Json;
        else if (it->is_string() && it->get_ref<const std::string&>() == "binary")
            watch.format = WireFormat::Binary;
        else
            return std::unexpected(badArgument("format", "\"json\" or \"binary\""));
    }
    if (auto it = json.find("latency_ms"); it != json.end()) {
        const double latency = it->is_number() ? it->get<double>() : -1;
        if (!std::isfinite(latency) || latency < 0)
            return std::unexpected(badArgument("latency_ms", "a number >= 0"));
        watch.latencyMs = latency;
    }
    return watch;
}

} // namespace

std::string_view formatName(WireFormat format) {
    return format == WireFormat::Binary ? "binary" : "json";
}

void appendAccelJson(std::string& out, const Reading& reading, bool raw, bool temp, bool gyro,
                     bool gyroRaw) {
    const size_t before = out.size();
    out.resize_and_overwrite(before + AccelLine::kCapacity, [&](char* data, size_t) {
        AccelLine line(data + before);
        encodeAccelJson(line, reading, raw, temp, gyro, gyroRaw);
        return before + line.size();
    });
}

void appendAccelBinary(std::string& out, const Reading& reading, bool raw, bool temp, bool gyro,
                       bool gyroRaw) {
    using binary::RecordType;
    // [raw][temp][0: no gyro, 1: the gyro, 2: the gyro and its uncorrected part]
    static constexpr RecordType kTypes[2][2][3] = {
        {{RecordType::Accel, RecordType::AccelGyro, RecordType::AccelGyroRaw},
         {RecordType::AccelTemp, RecordType::AccelTempGyro, RecordType::AccelTempGyroRaw}},
        {{RecordType::AccelRaw, RecordType::AccelRawGyro, RecordType::AccelRawGyroRaw},
         {RecordType::AccelRawTemp, RecordType::AccelRawTempGyro, RecordType::AccelRawTempGyroRaw}},
    };
    gyro = gyro || gyroRaw;
    const size_t plain = temp ? (raw ? binary::kAccelRawTempSize : binary::kAccelTempSize)
                              : (raw ? binary::kAccelRawSize : binary::kAccelSize);
    putHeader(out,
              kTypes[raw][temp][gyroRaw ? 2
                                : gyro  ? 1
                                        : 0],
              plain + (gyro ? binary::kGyroSize : 0) + (gyroRaw ? binary::kGyroRawSize : 0));
    putLe(out, reading.seq);
    putLe(out, reading.timestampNs);
    for (double value : reading.corrected)
        putFloat(out, value);
    if (raw)
        putUncorrectedBinary(out, reading.raw, reading.counts);
    // The new field goes last: a temp record is its plain one plus 4 bytes.
    if (temp)
        putFloat(out, reading.temperatureC);
    // The gyro after everything: a gyro record is its plain one plus 12 bytes.
    if (gyro)
        for (size_t axis = 0; axis < 3; ++axis)
            putFloat(out, reading.gyro ? (*reading.gyro)[axis]
                                       : std::numeric_limits<double>::quiet_NaN());
    // And its uncorrected part last: a gyro_raw record is its gyro one plus 20 bytes.
    if (gyroRaw) {
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        if (reading.gyro)
            putUncorrectedBinary(out, reading.gyroRaw, reading.gyroCounts);
        else
            putUncorrectedBinary(out, {nan, nan, nan}, {});
    }
}

std::string helloJson(const StreamInfo& info, const ClientView& view) {
    Json json;
    json["class"] = "HELLO";
    json["proto"] = kProtocolVersion;
    json["proto_minor"] = kProtocolMinor;
    json["version"] = ACCELCAL_VERSION;
    json["device"] = info.device;
    json["rate_hz"] = number(info.rateHz);
    json["units"] = kUnits;
    json["clock"] = kTimestampClock;
    json["calibrated"] = info.calibrated;
    json["calibration_id"] = nullable(info.calibrationId);
    putDeviceCondition(json, info);
    putViewChoices(json, view);
    json["latency_ms"] = latencyNumber(view.latencyMs);
    return dump(json);
}

std::string watchJson(const StreamInfo& info, const ClientView& view) {
    return dump(viewJson("WATCH", info, view));
}

std::string calibrationJson(const StreamInfo& info) {
    Json json;
    json["class"] = "CALIBRATION";
    json["calibrated"] = info.calibrated;
    json["calibration_id"] = nullable(info.calibrationId);
    return dump(json);
}

std::string deviceJson(const StreamInfo& info) {
    Json json;
    json["class"] = "DEVICE";
    json["device"] = info.device;
    json["rate_hz"] = number(info.rateHz);
    putDeviceCondition(json, info);
    return dump(json);
}

std::string droppedJson(uint64_t count) {
    Json json;
    json["class"] = "DROPPED";
    json["count"] = count;
    return dump(json);
}

std::string pongJson(std::string_view idJson) {
    std::string text = R"({"class":"PONG")";
    if (!idJson.empty()) {
        text += R"(,"id":)";
        text += idJson;
    }
    text += '}';
    return text;
}

std::string errorJson(std::string_view code, std::string_view message) {
    Json json;
    json["class"] = "ERROR";
    json["code"] = code;
    json["message"] = message;
    return dump(json);
}

void appendControl(std::string& out, WireFormat format, std::string_view json) {
    if (format == WireFormat::Json) {
        out += json;
        out += '\n';
        return;
    }
    // Control messages are a few hundred bytes; a u16 length always holds them.
    const size_t length = std::min(json.size(), size_t{0xffff} - binary::kHeaderSize);
    putHeader(out, binary::RecordType::Text, binary::kHeaderSize + length);
    out.append(json.substr(0, length));
}

unsigned decimationFor(double deviceHz, double requestedHz) {
    if (!(deviceHz > 0) || !(requestedHz > 0) || requestedHz >= deviceHz)
        return 1;
    const double ratio = std::round(deviceHz / requestedHz);
    return ratio > 1e6 ? 1'000'000 : static_cast<unsigned>(ratio);
}

LatencyGrant latencyFor(double deviceHz, double defaultMs, double requestedMs) {
    const double wanted = requestedMs > 0 ? std::min(requestedMs, defaultMs) : defaultMs;
    if (!(deviceHz > 0) || !std::isfinite(deviceHz))
        return {0, wanted};
    // The default rounds to the nearest period (40 ms at 333 Hz: 13 samples,
    // 39 ms), a request down (a client asking for 2 ms must not get 3).
    const double defaultSamples = std::max(1.0, std::round(defaultMs * deviceHz / 1000));
    const double samples =
        requestedMs > 0
            ? std::clamp(std::floor(requestedMs * deviceHz / 1000 + 1e-9), 1.0, defaultSamples)
            : defaultSamples;
    // Bounded: the largest default (1 s) at the fastest rate is 1000 samples.
    const size_t n = samples > 1e6 ? 1'000'000 : size_t(samples);
    return {n, double(n) * 1000 / deviceHz};
}

std::expected<Command, CommandError> parseCommand(std::string_view line) {
    const Json json = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (json.is_discarded())
        return std::unexpected(CommandError{"bad-json", "Command is not valid JSON"});
    if (!json.is_object())
        return std::unexpected(CommandError{"bad-json", "Command must be a JSON object"});
    const auto cmd = json.find("cmd");
    if (cmd == json.end() || !cmd->is_string())
        return std::unexpected(CommandError{"bad-command", "Command has no \"cmd\" string"});

    const auto& name = cmd->get_ref<const std::string&>();
    if (name == "watch")
        return parseWatch(json);
    if (name == "hello")
        return HelloCommand{};
    if (name == "ping") {
        PingCommand ping;
        if (auto id = json.find("id"); id != json.end()) {
            if (!id->is_primitive())
                return std::unexpected(badArgument("id", "a string, number, boolean or null"));
            ping.idJson = dump(*id);
        }
        return ping;
    }
    return std::unexpected(CommandError{
        "unknown-command", fmt::format("Unknown command {}", dump(Json(name.substr(0, 64))))});
}

} // namespace accel::stream
