// SPDX-License-Identifier: LGPL-2.1-or-later
#include "wizard/calibration_wizard.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "capture/screening.h"
#include "capture/still_detector.h"
#include "fit/gravity.h"

namespace accel {

namespace {

constexpr double kNsPerSecond = 1e9;
constexpr const char* kAxisNames[] = {"x", "y", "z"};

// Seconds of stillness after which motion is a moved pose, not the hand
// letting go.
constexpr double kSettledSeconds = 1.0;

// No driver leaves a second between samples: a larger step, or one
// backwards, is the clock being set.
constexpr int64_t kMaxSampleGapNs = 1'000'000'000;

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

Vec3 averageCounts(const std::vector<std::array<double, 3>>& counts) {
    const WindowStats stats = windowStats(counts, 1.0);
    return Vec3(stats.mean[0], stats.mean[1], stats.mean[2]);
}

} // namespace

const char* wizardStateName(WizardState state) {
    switch (state) {
    case WizardState::Idle:
        return "idle";
    case WizardState::Waiting:
        return "waiting";
    case WizardState::Capturing:
        return "capturing";
    case WizardState::Review:
        return "review";
    case WizardState::Failed:
        return "failed";
    }
    return "idle";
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
    detect_ = false;
    needMotion_ = false;
    tracker_ = {};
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
        return fail(ErrorKind::InvalidState,
                    fmt::format("Failed to capture: the wizard is {}, not waiting",
                                wizardStateName(state_)));
    if (pose > design_.size())
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("Failed to capture: pose {} is not in the {}-pose design", pose,
                                design_.size()));
    if (pose > 0 && captured_[pose - 1])
        return fail(ErrorKind::Rejected,
                    fmt::format("Failed to capture: pose {} ({}) is already captured", pose,
                                design_[pose - 1].label));
    beginCapture(pose > 0 ? pose : pose_, pose == 0, std::nullopt);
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
        sample.timestampNs = sampleTime(sample.timestampNs);
        if (state_ == WizardState::Waiting && options_.autoCapture)
            feedWaiting(sample);
        else if (state_ == WizardState::Capturing)
            feedCapturing(sample);
    }
}

std::span<const Sample> CalibrationWizard::StillTracker::run() const {
    if (!detector.still())
        return {};
    return std::span<const Sample>(samples).subspan(detector.runBegin() - first,
                                                    detector.runEnd() - detector.runBegin());
}

CalibrationWizard::WindowVerdict CalibrationWizard::track(StillTracker& tracker,
                                                          const Sample& sample) const {
    const std::array<double, 3> reading = {sample.counts[0] * options_.scale,
                                           sample.counts[1] * options_.scale,
                                           sample.counts[2] * options_.scale};
    const WindowVerdict verdict = tracker.detector.add(sample.timestampNs, reading);
    tracker.samples.push_back(sample);
    if (verdict != WindowVerdict::Pending) {
        // Drop what neither the run nor the window in progress holds.
        const uint64_t keep = tracker.detector.still() ? std::min(tracker.detector.runBegin(),
                                                                  tracker.detector.windowBegin())
                                                       : tracker.detector.windowBegin();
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

void CalibrationWizard::feedWaiting(const Sample& sample) {
    const auto verdict = track(tracker_, sample);
    if (verdict == WindowVerdict::Pending)
        return;
    if (verdict == WindowVerdict::Moved)
        needMotion_ = false;
    if (needMotion_ || runSeconds(tracker_) < options_.autoStillSeconds)
        return;
    const Vec3 mean = averageCounts(countsOf(tracker_.run()));
    if (!poseMatchAngle(design_[pose_ - 1], mean, kPoseToleranceDeg)) {
        // Resting somewhere else for a whole capture's time: say why it is not
        // captured (once per rest), so the person is not left waiting.
        if (runSeconds(tracker_) >= options_.secondsPerPose) {
            unsigned target = pose_;
            const auto reason = checkCapturedPose(target, mean, tracker_.run());
            needMotion_ = true;
            if (reason) {
                lastError_ = *reason;
                if (listener_)
                    listener_->poseRejected(pose_, *reason);
            }
        }
        return;
    }
    // The board rests in the pose asked for: capture, keeping the still
    // samples already seen.
    StillTracker carried = std::move(tracker_);
    beginCapture(pose_, false, carried.run().front().timestampNs);
    tracker_ = std::move(carried);
    setProgress(std::min(1.0, runSeconds(tracker_) / options_.secondsPerPose));
}

void CalibrationWizard::beginCapture(unsigned target, bool detect, std::optional<int64_t> startNs) {
    pose_ = target;
    detect_ = detect;
    tracker_ = {};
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
    // Motion once the board has settled is a moved pose; before, it is the
    // hand letting go, and the capture simply starts over.
    if (run < before && before >= kSettledSeconds) {
        rejectCapture(fmt::format("the board moved during the capture (after {:.1f} s still); "
                                  "hold it still until the capture completes",
                                  before));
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
                                  options_.secondsPerPose, timeout));
}

std::optional<std::string>
CalibrationWizard::checkCapturedPose(unsigned& target, const Vec3& meanCounts,
                                     std::span<const Sample> samples) const {
    for (int a = 0; a < 3; ++a) {
        size_t rails = 0;
        bool changes = false;
        for (const Sample& s : samples) {
            rails += (s.counts[a] == INT16_MIN || s.counts[a] == INT16_MAX) ? 1 : 0;
            changes = changes || s.counts[a] != samples.front().counts[a];
        }
        if (rails > 0)
            return fmt::format("axis {} is saturated ({} samples at the int16 rail)", kAxisNames[a],
                               rails);
        if (!changes)
            return fmt::format("axis {} is stuck at {} counts", kAxisNames[a],
                               samples.front().counts[a]);
    }

    const double gravity = resolvedGravity().value_or(kStandardGravity);
    const double magnitude = meanCounts.norm() * options_.scale;
    if (std::abs(magnitude - gravity) > kMagnitudeTolerance * gravity)
        return fmt::format("the reading is {:.2f} m/s^2, not gravity ({:.2f}): check the scale",
                           magnitude, gravity);

    const auto match = matchPose(design_, meanCounts, kPoseToleranceDeg);
    if (detect_) {
        if (!match)
            return std::string("the board is in none of the design's poses; see the pose "
                               "instructions");
        target = static_cast<unsigned>(*match + 1);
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
        rejectCapture(*reason);
        return;
    }
    CapturedPose pose;
    pose.mean = mean;
    pose.firstNs = samples.front().timestampNs;
    pose.lastNs = samples.back().timestampNs;
    pose.counts = std::move(counts);
    captured_[target - 1] = std::move(pose);
    tracker_ = {};
    needMotion_ = true;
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

void CalibrationWizard::rejectCapture(const std::string& reason) {
    const unsigned pose = pose_;
    lastError_ = reason;
    tracker_ = {};
    // The board is likely still where it was: auto capture waits for it to move.
    needMotion_ = true;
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
