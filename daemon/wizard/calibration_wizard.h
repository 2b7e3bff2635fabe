// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdint>
#include <expected>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "capture/calibrate.h"
#include "capture/capture.h"
#include "capture/pose_design.h"
#include "capture/still_detector.h"
#include "fit/gravity.h"
#include "sensor/sample.h"
#include "wizard/gyro_moves.h"

namespace accel {

enum class WizardState { Idle, Waiting, Capturing, Review, Failed };

// "idle", "waiting", "capturing", "review", "failed" (the D-Bus State values).
const char* wizardStateName(WizardState state);

struct WizardOptions {
    unsigned poses = 9;          // 9, 12 or 18 (poseDesign())
    double secondsPerPose = 3.0; // still data kept per pose
    // Local g; else kStandardGravity with a warning in the report.
    GravitySetting gravity;
    bool autoCapture = true; // capture as soon as the board rests in the pose asked for
    // Auto capture takes whichever pose still to do the board rests in
    // (PX4's "any of the orientations shown"), not only the pose asked for;
    // pose() is then only a suggestion, the next one still to do.
    bool anyOrder = false;
    double scale = 0;   // in_accel_scale of the device, m/s^2 per count (required)
    double rateHz = 0;  // nominal sample rate, for the exported capture (0: measured)
    std::string device; // device name, for the exported capture
    // A capture that is not still for secondsPerPose within this long (at
    // least secondsPerPose + 17 s) fails.
    double captureTimeoutSeconds = 20.0;
    // Auto capture starts after the board has been still this long.
    double autoStillSeconds = 1.0;
};

/*
 * The calibration wizard: a pure state machine, fed raw samples; all time
 * comes from the samples' timestamps.  No I/O, no clock, no bus: the D-Bus
 * service wraps each method in a thin handler and forwards the Listener's
 * events as signals.
 *
 *   idle --start()--> waiting --capture(n) or auto--> capturing
 *   capturing --still for secondsPerPose, checks pass--> waiting (next pose)
 *                                         (or review after the last pose)
 *   capturing --moved / never still / duplicate / wrong pose / rails-->
 *             waiting (poseRejected; the same pose is asked for again)
 *
 * One still detector follows the live samples in every state, so that a
 * rejection or a capture never costs the stillness already seen.  Auto
 * capture starts whenever the board has been still for autoStillSeconds in
 * the pose asked for, whatever happened before, and completes once it has
 * been still for secondsPerPose (plus at most one detector window).  The
 * only memory of the past is the still run that has been dealt with (a
 * capture, or a rejection of what the board rests in): that same rest is
 * neither captured nor reported again; any new rest is judged afresh.
 *   review --fit() ok--> review (report kept) --finish()--> idle
 *   review --extend(n)--> waiting (the poses added)
 *   review --fit() fails--> failed --start()--> waiting
 *   any --cancel()--> idle
 *
 * With anyOrder, auto capture starts whenever the board has been still for
 * autoStillSeconds in any pose still to do, and a rest in a pose already
 * captured is said once (poseRejected) and never taken as a new one.
 *
 * Poses are numbered from 1 in the design's order.
 */
class CalibrationWizard {
public:
    class Listener {
    public:
        virtual ~Listener() = default;
        virtual void stateChanged(WizardState /*state*/) {}
        virtual void poseCaptured(unsigned /*pose*/) {}
        virtual void poseRejected(unsigned /*pose*/, const std::string& /*reason*/) {}
        virtual void progress(double /*fraction*/) {}
        // After fit() (ok: the report's summary; else the reason) and cancel().
        virtual void finished(bool /*ok*/, const std::string& /*message*/) {}
    };

    explicit CalibrationWizard(Listener* listener = nullptr);

    // From idle or failed (or review: restarts).  InvalidState while a
    // capture is in progress, InvalidArgs for bad options (pose count,
    // seconds, scale, g).
    Result<void> start(const WizardOptions& options);

    /*
     * Asks for pose `pose` (1-based) to be captured now, or, with 0, for
     * whatever pose of the design the board is found in.  Only in waiting
     * (InvalidState otherwise); InvalidArgs for a pose outside the design,
     * Rejected for one already captured.
     */
    Result<void> capture(unsigned pose);

    /*
     * Review -> waiting for more poses: the design becomes the `poses` one,
     * which must be larger and hold every pose captured (by label); those
     * keep their data, and the new ones are asked for next.  9 -> 12 keeps
     * every number (pose_design.h).  InvalidState outside review,
     * InvalidArgs for a design that cannot grow so.
     */
    Result<void> extend(unsigned poses);

    // Feeds live samples (any batch size, in time order).
    void feed(std::span<const Sample> samples);

    // Fits the captured poses.  Only in review (a failure otherwise).
    std::expected<CalibrationReport, CalibrationFailure> fit();

    // Review -> idle once the caller has stored the result.
    Result<void> finish();

    // Abandons the run (any state -> idle); finished(false, "cancelled").
    void cancel();

    // The poses captured so far, raw counts, with scale, rate, g, device.
    Capture exportCapture() const;

    WizardState state() const { return state_; }
    unsigned pose() const { return pose_; } // pose asked for, 1-based; 0 when none
    unsigned poseCount() const { return static_cast<unsigned>(design_.size()); }
    double progress() const { return progress_; } // 0..1 within the current capture
    bool isCaptured(unsigned pose) const;
    unsigned capturedCount() const;
    // The pose spec (1-based), for DescribePose; nullopt outside the design.
    std::optional<PoseSpec> describePose(unsigned pose) const;
    const std::optional<CalibrationReport>& report() const { return report_; }
    const WizardOptions& options() const { return options_; }
    // Why the last rejection or failure happened (empty when none).
    const std::string& lastError() const { return lastError_; }
    // The gyro's mean counts of each captured pose that has one (gyro_pose.h).
    std::vector<Vec3> gyroPoseMeans() const;
    // The gyro's readings of the moves between the poses captured, in the
    // order they were captured (gyro_moves.h).
    const GyroMoveRecorder& gyroMoves() const { return gyroMoves_; }

private:
    struct CapturedPose {
        std::vector<std::array<double, 3>> counts;
        Vec3 mean = Vec3::Zero(); // counts
        int64_t firstNs = 0, lastNs = 0;
        std::optional<double> temperatureC; // mean die temperature, when known
        std::optional<Vec3> gyroMean;       // gyro counts at rest, when the device has one
    };

    // The one still detector (capture/still_detector.h) over the live
    // samples, and the samples it may still need: its run and its window.
    struct StillTracker {
        StillDetector detector;
        std::vector<Sample> samples; // detector readings from `first` on
        uint64_t first = 0;
        std::span<const Sample> run() const;
    };
    using WindowVerdict = StillDetector::Verdict;

    WindowVerdict track(StillTracker& tracker, const Sample& sample) const;
    double runSeconds(const StillTracker& tracker) const;
    void setState(WizardState state);
    void setProgress(double fraction);
    void feedWaiting(const Sample& sample);
    void feedCapturing(const Sample& sample);
    void beginCapture(unsigned target, bool detect, std::optional<int64_t> startNs);
    void completeCapture();
    // `settled`: the reason is the rest itself (not motion or time), so the
    // same rest is not tried again.
    void rejectCapture(const std::string& reason, bool settled);
    bool runSettled() const;
    std::optional<std::string> checkCapturedPose(unsigned& target, const Vec3& meanCounts,
                                                 std::span<const Sample> samples) const;
    unsigned nextUncaptured(unsigned after) const;
    // "2 (-Z up), 5 (+Y up)": the poses still to do, for messages.
    std::string posesLeft() const;
    std::optional<double> resolvedGravity() const;
    int64_t sampleTime(int64_t timestampNs);

    Listener* listener_;
    WizardState state_ = WizardState::Idle;
    WizardOptions options_;
    std::vector<PoseSpec> design_;
    std::vector<std::optional<CapturedPose>> captured_;
    unsigned pose_ = 0;
    bool detect_ = false; // the capture in progress was asked with pose 0
    // The still run (its first reading) already captured, or rejected for
    // the pose it rests in: a rest is judged once, and a new one afresh.
    std::optional<uint64_t> settledRun_;
    double progress_ = 0;
    std::optional<int64_t> captureStartNs_; // timestamp of the capture's first sample
    // The wizard's own time line, built from the sample timestamps' steps:
    // a step of the driver's clock (it may be CLOCK_REALTIME) counts as one
    // sample period instead of shortening or stalling a capture.
    std::optional<int64_t> lastTimestampNs_;
    int64_t timeNs_ = 0;
    int64_t periodNs_ = 0;
    StillTracker tracker_;
    GyroMoveRecorder gyroMoves_;
    std::optional<CalibrationReport> report_;
    std::string lastError_;
};

} // namespace accel
