// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wizard/calibration_wizard.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "base/enum_names.h"
#include "capture/pose_samples.h"
#include "capture/screening.h"
#include "capture/still_detector.h"
#include "fit/gravity.h"
#include "wizard/gyro_pose.h"

namespace accel {

namespace {

constexpr double kNsPerSecond = 1e9;

// Seconds of stillness after which motion is a moved pose, not the hand
// letting go.
constexpr double kSettledSeconds = 1.0;

// No driver leaves a second between samples: a larger step, or one
// backwards, is the clock being set.
constexpr int64_t kMaxSampleGapNs = 1'000'000'000;

// A rest longer than this many capture times keeps only its newest samples:
// a board left lying for hours costs no memory, and a capture still gets
// more than secondsPerPose of still data.
constexpr double kKeptRunCaptures = 2.0;

// Time allowed beyond secondsPerPose for the board to come to rest.
constexpr double kSettleMarginSeconds = 17.0;

// |reading| must be gravity within this fraction, or the scale is wrong or
// the board was accelerating.
constexpr double kMagnitudeTolerance = 0.15;

double seconds(int64_t ns) {
    return static_cast<double>(ns) / kNsPerSecond;
}

std::vector<std::array<double, 3>> countsOf(std::span<const Sample> samples) {
    std::vector<std::array<double, 3>> counts;
    counts.reserve(samples.size());
    for (const Sample& s : samples)
        counts.push_back({double(s.counts[0]), double(s.counts[1]), double(s.counts[2])});
    return counts;
}

// The samples' mean die temperature; none when no sample carries a usable one.
std::optional<double> meanTemperature(std::span<const Sample> samples) {
    double sum = 0;
    size_t n = 0;
    for (const Sample& s : samples) {
        if (std::isfinite(s.temperatureC)) {
            sum += s.temperatureC;
            ++n;
        }
    }
    const double mean = n ? sum / double(n) : 0;
    // Outside the part's range it is a broken channel, not a temperature.
    if (n == 0 || mean < kDieTemperatureMinC || mean > kDieTemperatureMaxC)
        return std::nullopt;
    return mean;
}

// The mean without the samples no still board reads (pose_samples.h: the
// rule screening applies to the same pose when it is fitted).
Vec3 averageCounts(const std::vector<std::array<double, 3>>& counts) {
    return robustPoseMean(counts).value_or(Vec3::Zero());
}

// "Failed to capture: the wizard is review, not waiting".
std::unexpected<Error> wrongWizardState(std::string_view action, WizardState state,
                                        std::string_view wanted) {
    return fail(ErrorKind::InvalidState, fmt::format("Failed to {}: the wizard is {}, not {}",
                                                     action, wizardStateName(state), wanted));
}

} // namespace

const char* wizardStateName(WizardState state) {
    static constexpr EnumName<WizardState> kWizardStateNames[] = {
        {WizardState::Idle, "idle"},
        {WizardState::Waiting, "waiting"},
        {WizardState::Capturing, "capturing"},
        {WizardState::Review, "review"},
        {WizardState::Failed, "failed"}};
    return enumName(kWizardStateNames, state);
}

CalibrationWizard::CalibrationWizard(Listener* listener) : listener_(listener) {
}

Result<void> CalibrationWizard::start(const WizardOptions& options) {
    if (state_ == WizardState::Capturing)
        return fail(ErrorKind::InvalidState, "Failed to start: a pose is being captured");
    if (!isSupportedPoseCount(options.poses))
        return fail(
            ErrorKind::InvalidArgs,
            fmt::format("Failed to start: {} poses is not a design (9, 12 or 18)", options.poses));
    // The still detector needs a window of at least minStillSeconds: a
    // shorter pose could never pass screening.
    if (!(options.secondsPerPose >= StillOptions{}.minStillSeconds &&
          options.secondsPerPose <= 600))
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("Failed to start: seconds per pose must be {}-600",
                                StillOptions{}.minStillSeconds));
    if (!(options.scale > 0) || !std::isfinite(options.scale))
        return fail(ErrorKind::InvalidArgs, "Failed to start: the device scale is unknown");
    // The one rule for g (fit/gravity.h), as accelcald.conf and Start apply it.
    if (auto ok = options.gravity.resolve(); !ok)
        return fail(ok.error(), options.gravity.value ? "Failed to start: g" : "Failed to start");

    options_ = options;
    design_ = poseDesign(options.poses);
    captured_.assign(design_.size(), std::nullopt);
    pose_ = 1;
    detect_ = options.anyOrder;
    settledRun_.reset();
    tracker_ = {};
    gyroMoves_.start(options.rateHz);
    lastTimestampNs_.reset();
    timeNs_ = 0;
    periodNs_ = options.rateHz > 0 ? static_cast<int64_t>(kNsPerSecond / options.rateHz)
                                   : 20'000'000; // 50 Hz until the samples tell
    report_.reset();
    lastError_.clear();
    setProgress(0);
    setState(WizardState::Waiting);
    return {};
}

Result<void> CalibrationWizard::capture(unsigned pose) {
    if (state_ != WizardState::Waiting)
        return wrongWizardState("capture", state_, "waiting");
    if (pose > design_.size())
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("Failed to capture: pose {} is not in the {}-pose design", pose,
                                design_.size()));
    if (pose > 0 && captured_[pose - 1])
        return fail(ErrorKind::Rejected,
                    fmt::format("Failed to capture: pose {} ({}) is already captured", pose,
                                design_[pose - 1].label));
    // A rest not judged yet counts towards the capture; one already dealt
    // with (captured, or rejected for where it lies) does not: the caller
    // is about to put the board somewhere new, and the capture starts now.
    if (runSettled()) {
        tracker_ = {};
        settledRun_.reset();
    }
    beginCapture(pose > 0 ? pose : pose_, pose == 0, std::nullopt);
    return {};
}

Result<void> CalibrationWizard::extend(unsigned poses) {
    if (state_ != WizardState::Review)
        return wrongWizardState("extend", state_, "in review");
    if (!isSupportedPoseCount(poses) || poses <= design_.size())
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("Failed to extend: {} poses is not a larger design than the "
                                "session's {} (9, 12 or 18)",
                                poses, design_.size()));
    std::vector<PoseSpec> design = poseDesign(poses);
    // Every pose of the session must be in the new design; checked before
    // anything moves, so that a refusal leaves the session as it was.
    std::vector<size_t> place(design_.size());
    for (size_t i = 0; i < design_.size(); ++i) {
        const auto found = std::find_if(design.begin(), design.end(), [&](const PoseSpec& p) {
            return p.label == design_[i].label;
        });
        if (found == design.end())
            return fail(ErrorKind::InvalidArgs,
                        fmt::format("Failed to extend: the {}-pose design has no pose {}", poses,
                                    design_[i].label));
        place[i] = static_cast<size_t>(found - design.begin());
    }
    std::vector<std::optional<CapturedPose>> captured(design.size());
    for (size_t i = 0; i < design_.size(); ++i)
        captured[place[i]] = std::move(captured_[i]);
    options_.poses = poses;
    design_ = std::move(design);
    captured_ = std::move(captured);
    report_.reset();
    lastError_.clear();
    // The board still lies in the last pose: that rest is dealt with
    // (settledRun_), and the first pose added is asked for.
    pose_ = nextUncaptured(static_cast<unsigned>(design_.size()));
    setProgress(0);
    setState(WizardState::Waiting);
    return {};
}

int64_t CalibrationWizard::sampleTime(int64_t timestampNs) {
    if (!lastTimestampNs_) {
        lastTimestampNs_ = timestampNs;
        return timeNs_;
    }
    int64_t step = timestampNs - *lastTimestampNs_;
    lastTimestampNs_ = timestampNs;
    if (step <= 0 || step > kMaxSampleGapNs)
        step = periodNs_;
    else
        periodNs_ = step;
    timeNs_ += step;
    return timeNs_;
}

void CalibrationWizard::feed(std::span<const Sample> input) {
    for (Sample sample : input) {
        const int64_t rawNs = sample.timestampNs;
        sample.timestampNs = sampleTime(rawNs);
        // The moves between poses, also in review: Extend() continues the run.
        if (state_ != WizardState::Idle && state_ != WizardState::Failed)
            gyroMoves_.add(rawNs, sample.timestampNs, sample.gyroCounts);
        if (state_ == WizardState::Waiting)
            feedWaiting(sample);
        else if (state_ == WizardState::Capturing)
            feedCapturing(sample);
    }
}

std::span<const Sample> CalibrationWizard::StillTracker::run() const {
    if (!detector.still())
        return {};
    // A long rest's oldest samples may be gone (kKeptRunCaptures).
    const uint64_t begin = std::max(detector.runBegin(), first);
    return std::span<const Sample>(samples).subspan(begin - first, detector.runEnd() - begin);
}

CalibrationWizard::WindowVerdict CalibrationWizard::track(StillTracker& tracker,
                                                          const Sample& sample) const {
    const std::array<double, 3> reading = {sample.counts[0] * options_.scale,
                                           sample.counts[1] * options_.scale,
                                           sample.counts[2] * options_.scale};
    const WindowVerdict verdict = tracker.detector.add(sample.timestampNs, reading);
    tracker.samples.push_back(sample);
    if (verdict != WindowVerdict::Pending) {
        // Drop what neither the run nor the window in progress holds, and
        // the oldest part of a long run.
        const StillDetector& d = tracker.detector;
        uint64_t keep = d.still() ? std::min(d.runBegin(), d.windowBegin()) : d.windowBegin();
        const auto kept = static_cast<uint64_t>(
            std::ceil(kKeptRunCaptures * options_.secondsPerPose * kNsPerSecond /
                      static_cast<double>(std::max<int64_t>(periodNs_, 1))));
        if (d.readings() > kept)
            keep = std::max(keep, std::min(d.windowBegin(), d.readings() - kept));
        tracker.samples.erase(tracker.samples.begin(),
                              tracker.samples.begin() +
                                  static_cast<std::ptrdiff_t>(keep - tracker.first));
        tracker.first = keep;
    }
    return verdict;
}

double CalibrationWizard::runSeconds(const StillTracker& tracker) const {
    return tracker.detector.stillSeconds();
}

bool CalibrationWizard::runSettled() const {
    return tracker_.detector.still() && settledRun_ == tracker_.detector.runBegin();
}

void CalibrationWizard::feedWaiting(const Sample& sample) {
    // Tracked with or without auto capture: Capture() uses the rest so far.
    if (track(tracker_, sample) == WindowVerdict::Pending || !options_.autoCapture)
        return;
    // No latch but the rest already dealt with: whatever came before (a
    // rejection, a tap, a capture), a new rest is judged on its own.
    if (!tracker_.detector.still() || runSettled() ||
        runSeconds(tracker_) < options_.autoStillSeconds)
        return;
    const Vec3 mean = averageCounts(countsOf(tracker_.run()));
    if (options_.anyOrder) {
        // Whichever pose the board rests in, if it is still to do: the pose
        // check at the end (detect_) names it again from all the data.
        const auto match = matchPose(design_, mean, kPoseToleranceDeg);
        if (match && !captured_[*match]) {
            beginCapture(static_cast<unsigned>(*match + 1), true,
                         tracker_.run().front().timestampNs);
            setProgress(std::min(1.0, runSeconds(tracker_) / options_.secondsPerPose));
            return;
        }
    }
    if (options_.anyOrder || !poseMatchAngle(design_[pose_ - 1], mean, kPoseToleranceDeg)) {
        // Resting somewhere else for a whole capture's time: say why it is not
        // captured (once per rest), so the person is not left waiting.
        if (runSeconds(tracker_) >= options_.secondsPerPose) {
            unsigned target = pose_;
            // Judged as the waiting state asks: the pose asked for, or (any
            // order) whichever pose it is, never a past Capture(0)'s mode.
            detect_ = options_.anyOrder;
            const auto reason = checkCapturedPose(target, mean, tracker_.run());
            settledRun_ = tracker_.detector.runBegin();
            if (reason) {
                lastError_ = *reason;
                // Any order: the rejection names the pose the board is in.
                if (listener_)
                    listener_->poseRejected(options_.anyOrder ? target : pose_, *reason);
            }
        }
        return;
    }
    // The board rests in the pose asked for: capture, counting the still
    // samples already seen.
    beginCapture(pose_, false, tracker_.run().front().timestampNs);
    setProgress(std::min(1.0, runSeconds(tracker_) / options_.secondsPerPose));
}

void CalibrationWizard::beginCapture(unsigned target, bool detect, std::optional<int64_t> startNs) {
    // The tracker goes on: a board already still when Capture() is called
    // has that much of its capture done.
    pose_ = target;
    detect_ = detect;
    captureStartNs_ = startNs;
    setProgress(0);
    setState(WizardState::Capturing);
}

void CalibrationWizard::feedCapturing(const Sample& sample) {
    if (!captureStartNs_)
        captureStartNs_ = sample.timestampNs;
    const double before = runSeconds(tracker_);
    if (track(tracker_, sample) == WindowVerdict::Pending)
        return;
    const double run = runSeconds(tracker_);
    // Motion once the board has settled in this capture is a moved pose;
    // before, it is the hand letting go (or the board leaving where it lay
    // when Capture() was called), and the capture simply starts over.
    const double settled = std::min(before, seconds(sample.timestampNs - *captureStartNs_));
    if (run < before && settled >= kSettledSeconds) {
        rejectCapture(fmt::format("the board moved during the capture (after {:.1f} s still); "
                                  "hold it still until the capture completes",
                                  settled),
                      false);
        return;
    }
    setProgress(std::min(1.0, run / options_.secondsPerPose));
    if (run >= options_.secondsPerPose) {
        completeCapture();
        return;
    }
    // Long captures get the same margin to settle as short ones.
    const double timeout =
        std::max(options_.captureTimeoutSeconds, options_.secondsPerPose + kSettleMarginSeconds);
    if (seconds(sample.timestampNs - *captureStartNs_) > timeout)
        rejectCapture(fmt::format("the board was never still for {:.1f} s within {:.0f} s; "
                                  "put it down and let go",
                                  options_.secondsPerPose, timeout),
                      false);
}

std::optional<std::string>
CalibrationWizard::checkCapturedPose(unsigned& target, const Vec3& meanCounts,
                                     std::span<const Sample> samples) const {
    // A frozen sensor repeats its last sample exactly.  Noise makes even a
    // few equal readings in a row rare (1.8 mg RMS is 4 counts at +-16 g), so
    // a long run of them is a freeze, also when it began part-way through a
    // capture that counted stillness from before.
    const size_t stuckRun = std::max<size_t>(8, samples.size() / 4);
    for (int a = 0; a < 3; ++a) {
        size_t rails = 0;
        size_t run = 0;
        size_t longest = 0;
        int16_t longestValue = 0;
        for (size_t i = 0; i < samples.size(); ++i) {
            const int16_t v = samples[i].counts[a];
            rails += (v == INT16_MIN || v == INT16_MAX) ? 1 : 0;
            run = i > 0 && v == samples[i - 1].counts[a] ? run + 1 : 1;
            if (run > longest) {
                longest = run;
                longestValue = v;
            }
        }
        if (rails > 0)
            return fmt::format("axis {} is saturated ({} samples at the int16 rail)", kAxisName[a],
                               rails);
        if (longest >= stuckRun)
            return fmt::format("axis {} is stuck at {} counts ({} of {} samples in a row)",
                               kAxisName[a], longestValue, longest, samples.size());
    }

    const double gravity = resolvedGravity().value_or(kStandardGravity);
    const double magnitude = meanCounts.norm() * options_.scale;
    if (std::abs(magnitude - gravity) > kMagnitudeTolerance * gravity)
        return fmt::format("the reading is {:.2f} m/s^2, not gravity ({:.2f}): check the scale",
                           magnitude, gravity);

    const auto match = matchPose(design_, meanCounts, kPoseToleranceDeg);
    if (detect_) {
        if (!match)
            return options_.anyOrder
                       ? fmt::format("the board is in none of the design's poses; still to do: {}",
                                     posesLeft())
                       : std::string("the board is in none of the design's poses; see the pose "
                                     "instructions");
        target = static_cast<unsigned>(*match + 1);
        if (options_.anyOrder && captured_[*match])
            return fmt::format("this is pose {} ({}) again, already captured; still to do: {}",
                               target, design_[*match].label, posesLeft());
    } else if (!poseMatchAngle(design_[target - 1], meanCounts, kPoseToleranceDeg)) {
        const PoseSpec& asked = design_[target - 1];
        if (match && captured_[*match])
            return fmt::format("this is pose {} ({}) again, already captured; pose {} ({}) is "
                               "next: {}",
                               *match + 1, design_[*match].label, target, asked.label,
                               asked.instruction);
        if (match)
            return fmt::format("this looks like pose {} ({}), not pose {} ({}): {}", *match + 1,
                               design_[*match].label, target, asked.label, asked.instruction);
        return fmt::format("this is not pose {} ({}): it is {:.0f} degrees away; {}", target,
                           asked.label, angleBetweenDeg(asked.direction, meanCounts),
                           asked.instruction);
    }
    if (captured_[target - 1])
        return fmt::format("pose {} ({}) is already captured; turn the board to pose {}", target,
                           design_[target - 1].label, pose_);
    for (size_t i = 0; i < captured_.size(); ++i) {
        if (!captured_[i])
            continue;
        const double angle = angleBetweenDeg(captured_[i]->mean, meanCounts);
        if (angle < kRepeatAngleDeg)
            return fmt::format("repeats pose {} ({}): only {:.1f} degrees from it", i + 1,
                               design_[i].label, angle);
    }
    return std::nullopt;
}

void CalibrationWizard::completeCapture() {
    const std::span<const Sample> samples = tracker_.run();
    std::vector<std::array<double, 3>> counts = countsOf(samples);
    const Vec3 mean = averageCounts(counts);

    unsigned target = pose_;
    if (const auto reason = checkCapturedPose(target, mean, samples)) {
        rejectCapture(*reason, true);
        return;
    }
    CapturedPose pose;
    pose.mean = mean;
    pose.firstNs = samples.front().timestampNs;
    pose.lastNs = samples.back().timestampNs;
    pose.counts = std::move(counts);
    pose.temperatureC = meanTemperature(samples);
    pose.gyroMean = meanStillGyroCounts(samples, std::llround(kGyroEdgeSeconds * kNsPerSecond));
    gyroMoves_.poseCaptured(target, design_[target - 1].label, pose.mean, pose.firstNs,
                            pose.lastNs);
    captured_[target - 1] = std::move(pose);
    // The board still lies there: this rest is done with, the next pose
    // needs a new one.
    settledRun_ = tracker_.detector.runBegin();
    lastError_.clear();
    if (listener_)
        listener_->poseCaptured(target);

    if (capturedCount() == design_.size()) {
        pose_ = 0;
        setState(WizardState::Review);
        return;
    }
    pose_ = nextUncaptured(target);
    setProgress(0);
    setState(WizardState::Waiting);
}

void CalibrationWizard::rejectCapture(const std::string& reason, bool settled) {
    const unsigned pose = pose_;
    lastError_ = reason;
    // The tracker goes on: after motion or a timeout the rest that follows
    // is captured as soon as it is long enough (nothing of it is lost).
    // A rest rejected for where it lies is not tried again.
    if (settled && tracker_.detector.still())
        settledRun_ = tracker_.detector.runBegin();
    setProgress(0);
    setState(WizardState::Waiting);
    if (listener_)
        listener_->poseRejected(pose, reason);
}

unsigned CalibrationWizard::nextUncaptured(unsigned after) const {
    const unsigned n = poseCount();
    for (unsigned step = 1; step <= n; ++step) {
        const unsigned candidate = (after - 1 + step) % n + 1;
        if (!captured_[candidate - 1])
            return candidate;
    }
    return 0;
}

std::string CalibrationWizard::posesLeft() const {
    std::string list;
    for (size_t i = 0; i < captured_.size(); ++i)
        if (!captured_[i])
            list += fmt::format("{}{} ({})", list.empty() ? "" : ", ", i + 1, design_[i].label);
    return list;
}

std::expected<CalibrationReport, CalibrationFailure> CalibrationWizard::fit() {
    if (state_ != WizardState::Review)
        return std::unexpected(
            CalibrationFailure{fmt::format("the wizard is {}: {} of {} poses captured",
                                           wizardStateName(state_), capturedCount(), poseCount()),
                               {}});
    CalibrateOptions options;
    options.dropRejectedPoses = false;
    auto result = calibrate(exportCapture(), options);
    if (!result) {
        lastError_ = result.error().reason;
        report_.reset();
        setState(WizardState::Failed);
        if (listener_)
            listener_->finished(false, result.error().reason);
        return result;
    }
    report_ = *result;
    if (listener_) {
        std::string summary = fmt::format("calibrated from {} poses; design conditioning {:.1f}",
                                          result->poses.size(), result->designConditioning);
        if (result->fit.leaveOneOutRms && result->fit.leaveOneOutExpectedRms)
            summary += fmt::format("; leave-one-out error {:.2f} mg at the poses, {:.2f} mg "
                                   "expected at new orientations",
                                   *result->fit.leaveOneOutRms / kMilliG,
                                   *result->fit.leaveOneOutExpectedRms / kMilliG);
        listener_->finished(true, summary);
    }
    return result;
}

Result<void> CalibrationWizard::finish() {
    if (state_ != WizardState::Review || !report_)
        return fail(ErrorKind::InvalidState,
                    "Failed to finish: there is no fitted calibration to finish");
    setState(WizardState::Idle);
    return {};
}

void CalibrationWizard::cancel() {
    const bool wasActive = state_ != WizardState::Idle;
    design_.clear();
    captured_.clear();
    pose_ = 0;
    tracker_ = {};
    gyroMoves_.clear();
    report_.reset();
    setProgress(0);
    setState(WizardState::Idle);
    if (wasActive && listener_)
        listener_->finished(false, "cancelled");
}

bool CalibrationWizard::isCaptured(unsigned pose) const {
    return pose >= 1 && pose <= captured_.size() && captured_[pose - 1].has_value();
}

unsigned CalibrationWizard::capturedCount() const {
    return static_cast<unsigned>(std::count_if(captured_.begin(), captured_.end(),
                                               [](const auto& p) { return p.has_value(); }));
}

std::optional<PoseSpec> CalibrationWizard::describePose(unsigned pose) const {
    if (pose < 1 || pose > design_.size())
        return std::nullopt;
    return design_[pose - 1];
}

std::optional<double> CalibrationWizard::resolvedGravity() const {
    // Checked by start().
    const auto g = options_.gravity.resolve();
    if (!g || !*g)
        return std::nullopt;
    return (*g)->value();
}

Capture CalibrationWizard::exportCapture() const {
    Capture capture;
    capture.scale = options_.scale;
    capture.gravity = resolvedGravity();
    capture.device = options_.device;
    capture.rateHz = options_.rateHz;
    double measuredSamples = 0, measuredSeconds = 0;
    for (size_t i = 0; i < captured_.size(); ++i) {
        if (!captured_[i])
            continue;
        const CapturedPose& pose = *captured_[i];
        capture.poses.push_back({design_[i].label, pose.counts});
        capture.poses.back().temperatureC = pose.temperatureC;
        if (pose.counts.size() > 1) {
            measuredSamples += static_cast<double>(pose.counts.size() - 1);
            measuredSeconds += seconds(pose.lastNs - pose.firstNs);
        }
    }
    if (capture.rateHz <= 0 && measuredSeconds > 0)
        capture.rateHz = measuredSamples / measuredSeconds;
    return capture;
}

void CalibrationWizard::setState(WizardState state) {
    if (state == state_)
        return;
    state_ = state;
    if (listener_)
        listener_->stateChanged(state);
}

void CalibrationWizard::setProgress(double fraction) {
    // Signals are for people watching a bar: whole percents are enough.
    const bool changed = std::abs(fraction - progress_) >= 0.01 ||
                         (fraction != progress_ && (fraction == 0 || fraction == 1));
    if (!changed)
        return;
    progress_ = fraction;
    if (listener_)
        listener_->progress(fraction);
}

} // namespace accel
