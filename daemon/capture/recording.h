// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "capture/capture.h"
#include "capture/still_detector.h"

namespace accel {

/*
 * A continuous recording of raw counts.  Two text forms are read:
 *  - CSV with a rate: optional "key,value" header lines (one of them
 *    "Fs,100" or "rate_hz,100"), then a column header naming ax, ay, az
 *    and optionally t and gx, gy, gz (other columns are ignored), then rows;
 *  - imu_tk's whitespace-separated "t ax ay az" (the rate is taken from
 *    the timestamps).
 * A row that is short, long or not numbers is dropped and counted (one bad
 * row never loses a recording); the first one is named in `firstDropped`
 * ("line 17: expected 6 fields, found 5").  Only a file with no header or no
 * rate is an error.
 */
struct Recording {
    double rateHz = 0;
    std::vector<std::array<double, 3>> counts;
    std::vector<double> timesS; // per sample when the file has a time column, else empty
    // The gyroscope's readings, row for row with `counts` (as in the file:
    // counts, deg/s or rad/s), when the CSV has gx, gy, gz columns or a
    // gyro file was read beside it; else empty.
    std::vector<std::array<double, 3>> gyro;
    // Length of the static period at the start, when the file says
    // ("Initialization time,36.5"): the reference for interval detection.
    std::optional<double> initStaticSeconds;
    size_t droppedRows = 0;
    std::string firstDropped;
};

Result<Recording> parseRecording(std::string_view text);
// The same from `fd` (a regular file, from its offset), read as it is parsed:
// only the samples are held (at most kMaxCaptureSamples).
Result<Recording> readRecording(int fd);

/*
 * imu_tk keeps the gyroscope in a file of its own, "t gx gy gz", recorded
 * with the accelerometer's row for row: read from `fd` into
 * recording.gyro.  Files whose rows do not pair up (different counts, or
 * rows dropped from either) are refused.
 */
Result<void> readGyroRecording(int fd, Recording& recording);

/*
 * A recording file as a person names it (opened as capture files are:
 * regular, non-blocking, size-capped), with imu_tk's separate gyro file
 * when `gyroPath` is not empty.
 */
Result<Recording> loadRecordingFile(const std::string& path, const std::string& gyroPath = {});

/*
 * Interval detection settings for a recording: the defaults, with the
 * initial static period the file declares.
 */
IntervalOptions intervalOptionsFor(const Recording& recording);

/*
 * Cuts the still intervals out of a recording (imu_tk style, see
 * findStillIntervals()) and turns each into a pose labelled
 * "interval N (t0-t1 s)".
 */
Result<Capture> captureFromRecording(const Recording& recording, double scale,
                                     const IntervalOptions& options);

} // namespace accel
