// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/pose_drawing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "capture/pose_design.h"

namespace accel::cli {

namespace {

using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;
constexpr int kCanvasWidth = 48;
constexpr int kCanvasHeight = 17;
constexpr double kScale = 1.5; // rows per board unit; columns are twice as dense

// The board as drawn: a 6 x 4 plate in the sensor's x-y plane, a chip on its
// +z face.
constexpr double kHalfLength = 3.0;
constexpr double kHalfWidth = 2.0;
constexpr double kChip = 0.7;
constexpr double kChipHeight = 0.5;

class Canvas {
public:
    Canvas() : rows_(kCanvasHeight, std::string(kCanvasWidth, ' ')) {}

    void put(int col, int row, char c) {
        if (row >= 0 && row < kCanvasHeight && col >= 0 && col < kCanvasWidth)
            rows_[row][col] = c;
    }

    // Writes text centred on a cell, kept inside the canvas.
    void label(int col, int row, const std::string& text) {
        int start = std::clamp(col - static_cast<int>(text.size()) / 2, 0,
                               kCanvasWidth - static_cast<int>(text.size()));
        for (size_t i = 0; i < text.size(); i++)
            put(start + static_cast<int>(i), row, text[i]);
    }

    // A straight line with the character that matches its slope on screen.
    void line(double c0, double r0, double c1, double r1, char fill = 0) {
        double dc = c1 - c0, dr = r1 - r0;
        char c = fill;
        if (!c) {
            if (std::fabs(dr) * 2 <= std::fabs(dc) * 0.5)
                c = '-';
            else if (std::fabs(dc) <= std::fabs(dr) * 2 * 0.5)
                c = '|';
            else
                c = (dc > 0) == (dr < 0) ? '/' : '\\';
        }
        int steps = static_cast<int>(std::ceil(std::max(std::fabs(dc), std::fabs(dr))));
        for (int i = 0; i <= steps; i++) {
            double t = steps ? static_cast<double>(i) / steps : 0;
            put(static_cast<int>(std::lround(c0 + t * dc)),
                static_cast<int>(std::lround(r0 + t * dr)), c);
        }
    }

    // The rows that hold something down to the board's lowest point, then
    // the table it rests on; what would be under the table is not drawn.  A
    // margin on the left says which way is up.
    std::vector<std::string> finish(int lowestRow) {
        int bottom = std::clamp(lowestRow, 0, kCanvasHeight - 1);
        int top = bottom;
        for (int r = bottom; r >= 0; r--)
            if (rows_[r].find_first_not_of(' ') != std::string::npos)
                top = r;
        static constexpr std::array<const char*, 3> margin{"  ^   ", "  |   ", " up   "};
        std::vector<std::string> out;
        for (int r = top; r <= bottom; r++) {
            std::string row = rows_[r];
            row.erase(row.find_last_not_of(' ') + 1);
            size_t i = static_cast<size_t>(r - top);
            out.push_back((i < margin.size() ? margin[i] : "      ") + row);
        }
        out.push_back("      " + std::string(kCanvasWidth, '='));
        out.push_back("      " + std::string(kCanvasWidth / 2 - 3, ' ') + "table");
        return out;
    }

private:
    std::vector<std::string> rows_;
};

struct View {
    Vector3d right, up;
    std::string caption;
};

// Look along the sensor axis that gravity is least aligned with, so that the
// tilt shows; from the side that keeps the usual "board in front of you" view.
View chooseView(const Vector3d& direction) {
    Vector3d d = direction.normalized();
    int axis = 1; // prefer looking along y: the board lying in front of you
    for (int candidate : {0, 2})
        if (std::fabs(d[candidate]) < std::fabs(d[axis]) - 1e-9)
            axis = candidate;
    Vector3d toViewer = Vector3d::Zero();
    toViewer[axis] = axis == 2 ? 1.0 : -1.0;

    Vector3d up = d - d[axis] * Vector3d::Unit(axis);
    if (up.norm() < 1e-6)
        up = Vector3d::UnitZ();
    up.normalize();
    View view{up.cross(toViewer), up, ""};
    if (axis == 2)
        view.caption = "(seen from the chip side: +Z faces you)";
    else
        view.caption = fmt::format("(seen from the {} side: {} points away from you)",
                                   axisName(axis, -1), axisName(axis, +1));
    return view;
}

} // namespace

std::vector<std::string> drawPose(const Vector3d& direction) {
    View view = chooseView(direction);
    Canvas canvas;
    // Whole cells, so that the board and the chip do not round onto one row.
    const double centreCol = kCanvasWidth / 2, centreRow = kCanvasHeight / 2;
    auto col = [&](const Vector3d& p) { return centreCol + 2 * kScale * p.dot(view.right); };
    auto row = [&](const Vector3d& p) { return centreRow - kScale * p.dot(view.up); };
    auto segment = [&](const Vector3d& a, const Vector3d& b, char fill = 0) {
        canvas.line(col(a), row(a), col(b), row(b), fill);
    };

    // The plate's outline, then the chip on its +z face.
    std::array<Vector3d, 4> plate{
        Vector3d(-kHalfLength, -kHalfWidth, 0), Vector3d(kHalfLength, -kHalfWidth, 0),
        Vector3d(kHalfLength, kHalfWidth, 0), Vector3d(-kHalfLength, kHalfWidth, 0)};
    for (size_t i = 0; i < plate.size(); i++)
        segment(plate[i], plate[(i + 1) % plate.size()], '#');
    std::array<Vector3d, 4> chip{
        Vector3d(-kChip, -kChip, kChipHeight), Vector3d(kChip, -kChip, kChipHeight),
        Vector3d(kChip, kChip, kChipHeight), Vector3d(-kChip, kChip, kChipHeight)};
    for (size_t i = 0; i < chip.size(); i++)
        segment(chip[i], chip[(i + 1) % chip.size()], 'o');

    // Axis labels where the axis leaves the board; +Z as an arrow off the chip.
    for (int axis = 0; axis < 3; axis++) {
        Vector3d unit = Vector3d::Unit(axis);
        double onScreen = std::hypot(unit.dot(view.right), unit.dot(view.up));
        if (onScreen < 0.35)
            continue;
        double reach = axis == 0 ? kHalfLength + 1.0 : axis == 1 ? kHalfWidth + 1.0 : 3.2;
        if (axis == 2)
            segment(Vector3d(0, 0, kChipHeight + 0.6), Vector3d(0, 0, reach - 0.6), '.');
        Vector3d tip = reach * unit;
        canvas.label(static_cast<int>(std::lround(col(tip))),
                     static_cast<int>(std::lround(row(tip))), axisName(axis, +1));
    }
    double lowest = 0;
    for (const auto& corners : {plate, chip})
        for (const Vector3d& p : corners)
            lowest = std::max(lowest, row(p));
    std::vector<std::string> lines = canvas.finish(static_cast<int>(std::lround(lowest)));
    lines.push_back("      " + view.caption);
    return lines;
}

std::string describeDirection(const Vector3d& direction) {
    Vector3d d = direction.normalized();
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::fabs(d[a]) > std::fabs(d[b]); });
    int primary = order[0], secondary = order[1];
    std::string text = axisName(primary, d[primary]) + " up";
    double raise = std::asin(std::min(1.0, std::fabs(d[secondary]))) * 180.0 / kPi;
    if (raise >= 2.0) {
        // A tilt: from the face, lift the secondary axis' end by the angle
        // between that axis and the horizontal.
        text += fmt::format(", then raise the {} end by {:.0f} degrees",
                            axisName(secondary, d[secondary]), raise);
        double third = std::asin(std::min(1.0, std::fabs(d[order[2]]))) * 180.0 / kPi;
        if (third >= 2.0)
            text += fmt::format(" and the {} end by {:.0f} degrees",
                                axisName(order[2], d[order[2]]), third);
    }
    return text;
}

double tiltErrorDegrees(const Vector3d& target, const Vector3d& measured) {
    if (target.norm() == 0 || measured.norm() == 0)
        return 180.0;
    double c = target.normalized().dot(measured.normalized());
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
}

std::string tiltHint(const Vector3d& target, const Vector3d& measured) {
    if (measured.norm() == 0 || tiltErrorDegrees(target, measured) < 1.0)
        return {};
    // The axis that must gain the most "upness" is the end to lift.
    Vector3d gap = target.normalized() - measured.normalized();
    int axis = 0;
    for (int i = 1; i < 3; i++)
        if (std::fabs(gap[i]) > std::fabs(gap[axis]))
            axis = i;
    return "raise the " + axisName(axis, gap[axis]) + " side";
}

} // namespace accel::cli
