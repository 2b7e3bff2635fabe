// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/run_screen.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "base/text_escape.h"
#include "capture/pose_design.h"
#include "views/pose_drawing.h"
#include "views/progress_bar.h"

namespace accel::cli {

namespace {

// Plain output repeats the tilt at most this often, and only when it moved.
constexpr auto kTiltInterval = std::chrono::seconds(2);
constexpr double kTiltChangeDeg = 1.0;

std::string stateLine(const RunSnapshot& s) {
    if (s.state == "capturing")
        return "HOLD STILL  " + progressBar(s.progress);
    if (s.state == "waiting" && s.anyOrder)
        return "Rest the board in any pose still to do and keep it still: capture starts by "
               "itself.";
    if (s.state == "waiting")
        return "Move the board into this pose and keep it still: capture starts by itself.";
    if (s.state == "review")
        return "All poses captured: fitting...";
    if (s.state == "failed")
        return "The calibration failed.";
    return s.state;
}

} // namespace

std::string renderPosesLeftLine(const RunSnapshot& s) {
    if (!s.anyOrder || s.posesLeft.empty())
        return "";
    std::string line = "Any order: still to do: ";
    for (size_t i = 0; i < s.posesLeft.size(); ++i)
        line += (i ? ", " : "") + s.posesLeft[i];
    return line;
}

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

bool withinTolerance(const PoseInfo& pose, const Vec3& reading) {
    // The daemon's own rule (capture/pose_design.h): DescribePose gives the
    // direction, and a tilt is the one whose direction lies between two axes.
    PoseSpec spec;
    spec.direction = pose.direction.normalized();
    spec.tilt = (spec.direction.array().abs() > 1e-6).count() == 2;
    return poseMatchAngle(spec, reading, kPoseToleranceDeg).has_value();
}

std::string renderLiveLine(const RunSnapshot& s) {
    if (!s.reading || !s.poseInfo)
        return "Sensor: no reading yet";
    double error = tiltErrorDegrees(s.poseInfo->direction, *s.reading);
    // Inside the tolerance the wizard takes the pose as it is: a hint to
    // move would only make the person chase a degree.
    std::string hint = withinTolerance(*s.poseInfo, *s.reading)
                           ? "good, hold still"
                           : tiltHint(s.poseInfo->direction, *s.reading);
    return fmt::format("Tilt error {:5.1f} degrees{}   |a| = {:.3f} m/s^2   {}", error,
                       hint.empty() ? "" : ", " + hint, s.reading->norm(),
                       s.moving ? "moving" : "still");
}

namespace {

// The parts of the screen, from which a layout keeps what fits.
struct ScreenParts {
    std::vector<std::string> top;     // the title and the pose heading
    std::vector<std::string> drawing; // the board, the table, the caption
    std::vector<std::string> bottom;  // tilt, state, message, keys
};

void appendWrapped(std::vector<std::string>& out, const std::string& line, unsigned width) {
    for (std::string& part : wrapText(line, width))
        out.push_back(std::move(part));
}

std::vector<std::string> layOut(const ScreenParts& parts, unsigned width, bool blanks,
                                size_t drawingRows) {
    std::vector<std::string> lines;
    lines.push_back(parts.top.front());
    if (blanks)
        lines.push_back("");
    for (size_t i = 1; i < parts.top.size(); ++i)
        appendWrapped(lines, parts.top[i], width);
    for (size_t i = 0; i < drawingRows && i < parts.drawing.size(); ++i)
        appendWrapped(lines, parts.drawing[i], width);
    for (const std::string& line : parts.bottom)
        if (blanks || !line.empty())
            appendWrapped(lines, line, width);
    return lines;
}

} // namespace

std::string renderTemperatureLine(const RunSnapshot& s) {
    if (!s.temperatureC)
        return {};
    if (s.warming && s.temperatureRate)
        return fmt::format("Still {} up: the sensor is at {:.1f} degC and {} {:.1f} degC/min; its "
                           "offset drifts with it (up to 0.9 mg/degC). For the best calibration "
                           "wait until it settles (under 0.5 degC/min).",
                           *s.temperatureRate > 0 ? "warming" : "cooling", *s.temperatureC,
                           *s.temperatureRate > 0 ? "rising" : "falling",
                           std::fabs(*s.temperatureRate));
    if (s.temperatureRate)
        return fmt::format("Sensor temperature {:.1f} degC, steady ({:+.1f} degC/min)",
                           *s.temperatureC, *s.temperatureRate);
    return fmt::format("Sensor temperature {:.1f} degC", *s.temperatureC);
}

std::vector<std::string> renderScreen(const RunSnapshot& s, TerminalSize size, bool colour) {
    ScreenParts parts;
    parts.top.push_back(
        fmt::format("calib-wizard  --  {} of {} poses captured", s.captured, s.poseCount));
    // The g in use stays in sight until the first pose is done (the
    // screen clears what was said before it).
    if (!s.gravity.empty() && s.captured == 0)
        parts.top.push_back(s.gravity);
    if (std::string posesLeft = renderPosesLeftLine(s); !posesLeft.empty())
        parts.top.push_back(posesLeft);
    if (s.poseInfo && s.pose > 0) {
        std::vector<std::string> header = renderPoseHeader(s.pose, s.poseCount, *s.poseInfo);
        std::vector<std::string> drawing = drawPose(s.poseInfo->direction.normalized());
        // The header ends with the drawing: split them.
        size_t textRows = header.size() - drawing.size();
        parts.top.insert(parts.top.end(), header.begin(),
                         header.begin() + static_cast<long>(textRows));
        parts.drawing = std::move(drawing);
    }
    parts.bottom.push_back("");
    parts.bottom.push_back(renderLiveLine(s));
    parts.bottom.push_back(stateLine(s));
    if (std::string temperature = renderTemperatureLine(s); !temperature.empty())
        parts.bottom.push_back(std::move(temperature));
    parts.bottom.push_back(s.message);
    parts.bottom.push_back("");
    if (s.keys)
        parts.bottom.push_back("Keys: Enter = capture now   r = start over   q = quit");
    else if (s.state != "review")
        parts.bottom.push_back("Ctrl-C = quit");

    // The lines carry the daemon's and the files' text: escaped before they
    // are wrapped, so that the escapes count as the columns they take.
    for (std::vector<std::string>* part : {&parts.top, &parts.bottom})
        for (std::string& line : *part)
            line = escapeControl(line);

    const unsigned width = std::max(size.columns, 20u);
    const size_t rows = std::max(size.rows, 2u) - 1;
    // The drawing ends with the table, its label and the caption: the
    // label and the caption go first, the board itself last.
    const size_t full = parts.drawing.size();
    auto fit = [&] {
        for (bool blanks : {true, false})
            for (size_t drawingRows : {full, full > 2 ? full - 2 : full, size_t{0}})
                if (auto lines = layOut(parts, width, blanks, drawingRows); lines.size() <= rows)
                    return lines;
        // A tiny terminal: the title first, what fits below it.
        auto lines = layOut(parts, width, false, 0);
        lines.resize(rows);
        return lines;
    };
    std::vector<std::string> lines = fit();
    if (colour) {
        // After wrapping and fitting, so that escapes never count as columns.
        for (std::string& line : lines) {
            if (line.starts_with("Pose "))
                line = "\033[1m" + line + "\033[0m";
            else if (line.starts_with("HOLD STILL"))
                line = "\033[32m" + line + "\033[0m";
            else if (line.starts_with("Still warming") || line.starts_with("Still cooling"))
                line = "\033[33m" + line + "\033[0m";
        }
    }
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
    if (std::string posesLeft = renderPosesLeftLine(s); posesLeft != shownPosesLeft_) {
        if (!posesLeft.empty())
            lines.push_back(posesLeft);
        shownPosesLeft_ = posesLeft;
    }
    // The warm-up: said when it starts and when it ends, not per refresh.
    if (s.warming != shownWarming_) {
        if (s.warming)
            lines.push_back(renderTemperatureLine(s));
        else
            lines.push_back(renderTemperatureLine(s) + ": warmed up.");
        shownWarming_ = s.warming;
    }
    bool newPose = s.pose != shownPose_ && s.pose > 0 && s.poseInfo;
    // A rejection asks for the same pose again: show it again.
    bool again = s.state == "waiting" && shownState_ == "capturing" && s.pose == shownPose_;
    if ((newPose || again) && s.state != "review") {
        lines.push_back("");
        std::vector<std::string> header = renderPoseHeader(s.pose, s.poseCount, *s.poseInfo);
        // Room below the title for the state and two tilt lines.
        if (rows_ > 0 && header.size() + 6 > rows_)
            header.resize(header.size() - drawPose(s.poseInfo->direction.normalized()).size());
        for (const std::string& line : header)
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
