// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "fit/gravity.h"

namespace accel {

// A die temperature outside this is a broken channel, not a sensor's (the
// part works from -40 to 85 degC; the die runs warmer than the air).
inline constexpr double kDieTemperatureMinC = -40;
inline constexpr double kDieTemperatureMaxC = 125;

/*
 * The raw data of one static pose: counts exactly as the driver delivered
 * them (x, y, z).  Doubles so that a capture file with garbage in it can be
 * represented and screened (NaN, out of int16) rather than refused whole.
 */
struct RawPose {
    std::string label;
    std::vector<std::array<double, 3>> counts;
    // Rows that were not three entries ([x, y], [x, y, z, w], a string):
    // dropped when read, counted here so that screening reports them.
    size_t malformed = 0;
    // The pose's mean die temperature, degC (kDieTemperatureMinC..MaxC),
    // when the device gave one ("temperature_c" in the file).
    std::optional<double> temperatureC;
};

/*
 * What the numbers of a capture are.  Counts: raw ADC counts, V = (count -
 * countOffset) x scale (offset-binary data such as imu_tk's have an offset
 * of 32768).  G: multiples of standard gravity, V = value x kStandardGravity.
 * MetresPerSecond2: V = value.  Only counts are screened as int16.
 */
enum class CaptureUnits { Counts, G, MetresPerSecond2 };

// "counts", "g", "m/s2"; and back (nullopt for anything else).
const char* captureUnitsName(CaptureUnits units);
std::optional<CaptureUnits> parseCaptureUnits(std::string_view name);

/*
 * Caps that keep memory bounded whatever a file holds (issue 26).  Readers
 * take their input as a stream and keep only the samples (24 bytes each),
 * so what `fit` and `check` hold depends on these, never on the file's
 * size: at most kMaxCaptureSamples samples, 24 MB, and kMaxCapturePoses
 * poses.  A file beyond one is refused with a sentence saying so, as soon as
 * the reader gets there.
 */
inline constexpr size_t kMaxCaptureFileBytes = 64u << 20;
// 20 minutes at 50 Hz: a pose needs seconds.
inline constexpr size_t kMaxPoseSamples = 60000;
// A calibration has 6 to a few hundred poses; a recording's still intervals
// are tens.
inline constexpr size_t kMaxCapturePoses = 10000;
// Samples (or rows of a recording) in one file: a minute per pose for 30
// poses at 500 Hz, or a recording of almost three hours at 100 Hz.
inline constexpr size_t kMaxCaptureSamples = 1000000;

/*
 * A calibration capture: the input of an offline fit and what the wizard
 * exports.  `scale` is in_accel_scale (m/s^2 per count); `gravity` the
 * local g the capture was made under, when known.
 */
struct Capture {
    double scale = 0;
    std::optional<double> gravity;
    double rateHz = 0;
    std::string device;
    std::vector<RawPose> poses;
    // True when the poses were cut out of a continuous recording
    // automatically (so repeated orientations are expected, not mistakes).
    bool fromRecording = false;
    CaptureUnits units = CaptureUnits::Counts;
    double countOffset = 0;
    // False for recordings and means files: their unit is detected (and
    // said) unless the user states it.  An accelcal-capture/1 file is
    // counts by definition.
    bool unitsStated = true;
    // One mean per pose (--means): nothing about stillness can be screened.
    bool meansOnly = false;
    // What the reader dropped or assumed (rows skipped, a rate assumed).
    std::vector<std::string> warnings;
};

inline constexpr std::string_view kCaptureFormat = "accelcal-capture/1";

/*
 * The `accelcal-capture/1` JSON document (DESIGN.md):
 *   {"format": "accelcal-capture/1", "scale": 0.000598, "g": 9.7915,
 *    "rate_hz": 50, "device": "mpu6050",
 *    "poses": [{"label": "+Z up", "temperature_c": 31.4, "samples": [[x, y, z], ...]}, ...]}
 * "g", "rate_hz", "device", "label" and "temperature_c" (the pose's mean die
 * temperature, a number within kDieTemperatureMinC..MaxC) are optional.  Structural errors
 * (not JSON, wrong format tag, no poses) fail with -EINVAL and say where, in
 * our words.  One bad sample never loses the file: a row that is not three
 * entries is dropped and counted (RawPose::malformed); an entry that is not
 * a number (a string, null) is kept as NaN for the screening to count and
 * drop.  The document is read as a stream (no DOM): memory is the samples
 * kept, and a pose over kMaxPoseSamples fails with a message saying so.
 */
Result<Capture> parseCaptureJson(std::string_view text);
// The same document read from `fd` (a regular file, from its start) as it
// is parsed, without holding its text.  `path` names it in messages.
Result<Capture> readCaptureJson(int fd, const std::string& path);
std::string formatCaptureJson(const Capture& capture);

/*
 * Loads a capture file: `accelcal-capture/1` JSON, or a continuous
 * recording (see recording.h: CSV of raw counts with a rate, or imu_tk's
 * whitespace-separated "t ax ay az" text) whose still intervals become the
 * poses.  `scale` is used for recordings, which do not carry one (0: the
 * MPU6050's +-2 g value, kStandardGravity / 16384).
 */
Result<Capture> loadCaptureFile(const std::string& path, double scale = 0);

/*
 * A file of pose means: CSV (or blank-separated) rows of ax, ay, az, one row
 * a pose, with an optional header naming the columns (other columns are
 * ignored).  Rows that are short, long or not numbers are dropped and
 * counted.  The unit is detected unless stated.
 */
Result<Capture> parseMeans(std::string_view text);
Result<Capture> loadMeansFile(const std::string& path);

// The whole file, refused above kMaxCaptureFileBytes: a regular file only
// (base/file_read.h; a link the person named is followed), opened without
// ever blocking.
Result<std::string> readCaptureFile(const std::string& path);

// in_accel_scale of the MPU6050 at +-2 g, as the datasheet gives it (16384 LSB/g).
inline constexpr double kMpu6050Scale2g = kStandardGravity / 16384.0;

} // namespace accel
