// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "accelcal-config.h"
#include "base/unique_fd.h"
#include "clients/exit_code.h"
#include "fit/model.h"

namespace accel::cli {

/*
 * The recording of `calib-wizard thermal` (accelcal-thermal/2, /1 without
 * the gyro): the board
 * at rest in one orientation while it warms or cools, kept as one mean per
 * interval of still readings with its die temperature.  A warm-up takes
 * minutes to an hour and may outlive the machine (a reboot, a power cut),
 * so the file is appended line by line, each line on disk (fdatasync)
 * before the next interval starts, and `thermal --resume` continues it.
 *
 * Newline-delimited JSON, a header first:
 *
 *   {"format":"accelcal-thermal/2","device":"mpu6050","scale":0.000598,
 *    "interval_s":10,"started_us":1765533600000000}
 *   {"t_us":1765533610000000,"temp_c":25.512,"v":[0.1203,-0.0511,9.8712],
 *    "g":[0.0261,-0.0402,0.0139],"n":500}
 *
 * `v` is the interval's mean uncorrected reading V (counts x scale, m/s^2:
 * the offset drift is the sensor's own, whatever calibration is in use), `g`
 * the gyro's mean uncorrected output over the same readings (counts x
 * in_anglvel_scale, rad/s: its bias, nothing subtracted), `n` how many still
 * readings it averages.  Format /2 has `g` on every line; /1 (a board
 * without a gyro, and every recording made before) has none.
 *
 * The file is input like any other: bounded (kMaxRecordingBytes, lines of
 * kMaxRecordingLine), opened without following a symbolic link, only as a
 * regular file, every value checked.  A last line without its newline is
 * what a power cut during a write leaves: it is dropped, and said.
 */
// Under /var/lib/accelcal as a state file, in a directory of its own: a
// store configured at /var/lib/accelcal holds only what the daemon writes.
inline constexpr const char* kDefaultThermalRecording =
    ACCELCAL_LOCALSTATEDIR "/lib/accelcal/thermal/recording.ndjson";
inline constexpr std::string_view kThermalRecordingFormat = "accelcal-thermal/1";
inline constexpr std::string_view kThermalRecordingFormatV2 = "accelcal-thermal/2";
inline constexpr size_t kMaxRecordingBytes = 8u << 20;
inline constexpr size_t kMaxRecordingLine = 512;
// 8 MiB of ~110-byte lines; at the default 10 s interval, over a week.
inline constexpr size_t kMaxRecordingIntervals = 60000;

struct ThermalRecordingHeader {
    std::string device;
    double scale = 0;       // m/s^2 per count
    double intervalS = 0;   // seconds of still readings per interval
    uint64_t startedUs = 0; // CLOCK_REALTIME
    // 2: every interval has the gyro's mean (accelcal-thermal/2); 1: none.
    int version = 1;
};

struct ThermalInterval {
    uint64_t timeUs = 0; // end of the interval, CLOCK_REALTIME
    double temperatureC = 0;
    Vec3 v = Vec3::Zero(); // mean uncorrected reading, m/s^2
    uint64_t count = 0;
    // The gyro's mean uncorrected output, rad/s (format /2).
    std::optional<Vec3> gyro;
};

struct ThermalRecordingData {
    ThermalRecordingHeader header;
    std::vector<ThermalInterval> intervals;
    // Bytes of complete lines: where an append continues (a partial last
    // line, if any, lies beyond it).
    size_t completeBytes = 0;
    bool partialLineDropped = false;

    double lowC() const;
    double highC() const;
    double spanC() const { return intervals.empty() ? 0 : highC() - lowC(); }
};

// Parses a recording's text; `name` is what messages call it (its path).
// Failures are BadInput, naming the line and what is wrong with it.
Outcome<ThermalRecordingData> parseThermalRecording(std::string_view text, const std::string& name);

// Reads and parses the file at `path` (see above for what it refuses).
Outcome<ThermalRecordingData> loadThermalRecording(const std::string& path);

std::string formatHeaderLine(const ThermalRecordingHeader& header);
std::string formatIntervalLine(const ThermalInterval& interval);

/*
 * The recording open for appending, locked (flock) against a second
 * calib-wizard recording into it at the same time.
 */
class ThermalRecordingWriter {
public:
    // A new file (it must not exist): the header, on disk with its
    // directory entry before this returns.
    static Outcome<ThermalRecordingWriter> create(const std::string& path,
                                                  const ThermalRecordingHeader& header);
    // An existing recording, loaded and checked; a partial last line is cut
    // off before the first append.
    static Outcome<ThermalRecordingWriter> resume(const std::string& path,
                                                  ThermalRecordingData& data);
    ThermalRecordingWriter(ThermalRecordingWriter&& other) noexcept = default;
    ThermalRecordingWriter& operator=(ThermalRecordingWriter&&) = delete;

    // One line, written whole and on disk before it returns.
    Outcome<void> append(const ThermalInterval& interval);

private:
    ThermalRecordingWriter(UniqueFd fd, std::string path)
        : fd_(std::move(fd)), path_(std::move(path)) {}
    Outcome<void> writeLine(const std::string& line);

    UniqueFd fd_;
    std::string path_;
};

} // namespace accel::cli
