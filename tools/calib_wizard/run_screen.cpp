// SPDX-License-Identifier: LGPL-2.1-or-later
#include "run_screen.h"

#include <cmath>

#include <fmt/format.h>

#include "pose_drawing.h"
#include "progress_bar.h"

namespace accel::cli {

namespace {

// Plain output repeats the tilt at most this often, and only when it moved.
constexpr auto kTiltInterval = std::chrono::seconds(2);
constexpr double kTiltChangeDeg = 1.0;

std::string stateLine(const RunSnapshot& s) {
    if (s.state == "capturing")
        return "HOLD STILL  " + progressBar(s.progress);
    if (s.state == "waiting")
        return "Move the board into this pose and keep it still: capture starts by itself.";
    if (s.state == "review")
        return "All poses captured: fitting...";
    if (s.state == "failed")
        return "The calibration failed.";
    return s.state;
}

} // namespace

std::vector<std::string> renderPoseHeader(unsigned pose, unsigned count, const PoseInfo& info) {
    std::vector<std::string> lines;
    const Vec3 d = info.direction.normalized();
    lines.push_back(fmt::format("Pose {} of {}: {}", pose, count, info.label));
    lines.push_back(fmt::format("  Target: {}; gravity along ({:+.3f}, {:+.3f}, {:+.3f})",
                                describeDirection(d), d.x(), d.y(), d.z()));
    if (!info.instruction.empty())
        lines.push_back("  " + info.instruction);
    for (const std::string& line : drawPose(d))
        lines.push_back(line);
    return lines;
}

std::string renderLiveLine(const RunSnapshot& s) {
    if (!s.reading || !s.poseInfo)
        return "Sensor: no reading yet";
    double error = tiltErrorDegrees(s.poseInfo->direction, *s.reading);
    std::string hint = tiltHint(s.poseInfo->direction, *s.reading);
    return fmt::format("Tilt error {:5.1f} degrees{}   |a| = {:.3f} m/s^2   {}", error,
                       hint.empty() ? "" : ", " + hint, s.reading->norm(),
                       s.moving ? "moving" : "still");
}

std::vector<std::string> renderScreen(const RunSnapshot& s) {
    std::vector<std::string> lines;
    lines.push_back(
        fmt::format("calib-wizard  --  {} of {} poses captured", s.captured, s.poseCount));
    lines.push_back("");
    if (s.poseInfo && s.pose > 0)
        for (const std::string& line : renderPoseHeader(s.pose, s.poseCount, *s.poseInfo))
            lines.push_back(line);
    lines.push_back("");
    lines.push_back(renderLiveLine(s));
    lines.push_back(stateLine(s));
    lines.push_back(s.message);
    lines.push_back("");
    if (s.keys)
        lines.push_back("Keys: Enter = capture now   r = start over   q = quit");
    else if (s.state != "review")
        lines.push_back("Ctrl-C = quit");
    return lines;
}

std::vector<std::string> PlainLog::update(const RunSnapshot& s,
                                          std::chrono::steady_clock::time_point now) {
    std::vector<std::string> lines;
    if (s.message != shownMessage_) {
        if (!s.message.empty())
            lines.push_back(s.message);
        shownMessage_ = s.message;
    }
    bool newPose = s.pose != shownPose_ && s.pose > 0 && s.poseInfo;
    // A rejection asks for the same pose again: show it again.
    bool again = s.state == "waiting" && shownState_ == "capturing" && s.pose == shownPose_;
    if ((newPose || again) && s.state != "review") {
        lines.push_back("");
        for (const std::string& line : renderPoseHeader(s.pose, s.poseCount, *s.poseInfo))
            lines.push_back(line);
        shownPose_ = s.pose;
        shownTilt_ = -1;
    }
    if (s.state != shownState_) {
        if (s.state == "capturing")
            lines.push_back(fmt::format("Capturing pose {}: hold still", s.pose));
        else if (s.state == "waiting")
            lines.push_back("Waiting for the board to rest in this pose...");
        shownState_ = s.state;
        shownQuarter_ = -1;
    }
    if (s.state == "capturing") {
        int quarter = static_cast<int>(std::floor(s.progress * 4 + 1e-9));
        if (quarter > shownQuarter_) {
            lines.push_back("  " + progressBar(s.progress));
            shownQuarter_ = quarter;
        }
    }
    if (s.state == "waiting" && s.reading && s.poseInfo) {
        double tilt = tiltErrorDegrees(s.poseInfo->direction, *s.reading);
        if (now - tiltShownAt_ >= kTiltInterval && std::fabs(tilt - shownTilt_) >= kTiltChangeDeg) {
            lines.push_back("  " + renderLiveLine(s));
            shownTilt_ = tilt;
            tiltShownAt_ = now;
        }
    }
    return lines;
}

} // namespace accel::cli
