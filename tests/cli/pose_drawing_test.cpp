// SPDX-License-Identifier: LGPL-2.1-or-later
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "views/pose_drawing.h"
#include "views/progress_bar.h"

namespace accel::cli {
namespace {

using Eigen::Vector3d;

// Row of the first line containing `text`, or -1.
int rowOf(const std::vector<std::string>& lines, const std::string& text) {
    for (size_t i = 0; i < lines.size(); i++)
        if (lines[i].find(text) != std::string::npos)
            return static_cast<int>(i);
    return -1;
}

int rowsContaining(const std::vector<std::string>& lines, char c) {
    return static_cast<int>(std::count_if(lines.begin(), lines.end(), [&](const std::string& l) {
        return l.find(c) != std::string::npos && l.find("table") == std::string::npos &&
               l.find("===") == std::string::npos;
    }));
}

TEST(PoseDrawing, FlatBoardChipUpHasZAboveTheBoardAndATable) {
    auto lines = drawPose(Vector3d(0, 0, 1));
    int z = rowOf(lines, "+Z"), board = rowOf(lines, "###"), table = rowOf(lines, "====");
    ASSERT_GE(z, 0);
    ASSERT_GE(board, 0);
    ASSERT_GE(table, 0);
    EXPECT_LT(z, board);
    EXPECT_LT(board, table);
    EXPECT_EQ(rowsContaining(lines, '#'), 1); // edge-on: a flat line
    EXPECT_NE(rowOf(lines, "+Y points away from you"), -1);
}

TEST(PoseDrawing, UpsideDownPutsTheChipUnderTheBoard) {
    auto lines = drawPose(Vector3d(0, 0, -1));
    int chip = rowOf(lines, "o"), board = rowOf(lines, "###");
    ASSERT_GE(chip, 0);
    ASSERT_GE(board, 0);
    EXPECT_GT(chip, board);
}

TEST(PoseDrawing, StandingOnAnEdgeIsTallWithTheUpAxisOnTop) {
    auto lines = drawPose(Vector3d(1, 0, 0));
    EXPECT_GE(rowsContaining(lines, '#'), 6);
    int x = rowOf(lines, "+X");
    ASSERT_GE(x, 0);
    for (int r = 0; r < x; r++)
        EXPECT_EQ(lines[static_cast<size_t>(r)].find('#'), std::string::npos);
}

TEST(PoseDrawing, TiltIsDrawnSlanted) {
    double s = std::sin(30 * std::numbers::pi / 180), c = std::cos(30 * std::numbers::pi / 180);
    auto lines = drawPose(Vector3d(s, 0, c));
    int rows = rowsContaining(lines, '#');
    EXPECT_GT(rows, 1);                                                // neither flat ...
    EXPECT_LT(rows, rowsContaining(drawPose(Vector3d(1, 0, 0)), '#')); // ... nor standing
}

TEST(PoseDrawing, InPlaneTiltIsSeenFaceOn) {
    auto lines = drawPose(Vector3d(1, 1, 0).normalized());
    EXPECT_NE(rowOf(lines, "+Z faces you"), -1);
}

TEST(PoseDrawing, DescribesFacesAndTilts) {
    EXPECT_EQ(describeDirection(Vector3d(0, 0, 1)), "+Z up");
    EXPECT_EQ(describeDirection(Vector3d(0, -1, 0)), "-Y up");
    double s = std::sin(35 * std::numbers::pi / 180), c = std::cos(35 * std::numbers::pi / 180);
    EXPECT_EQ(describeDirection(Vector3d(s, 0, c)), "+Z up, then raise the +X end by 35 degrees");
    EXPECT_EQ(describeDirection(Vector3d(0, -c, -s)), "-Y up, then raise the -Z end by 35 degrees");
}

TEST(PoseDrawing, TiltErrorAndHint) {
    EXPECT_NEAR(tiltErrorDegrees(Vector3d(0, 0, 1), Vector3d(0, 0, 9.8)), 0, 1e-9);
    EXPECT_NEAR(tiltErrorDegrees(Vector3d(0, 0, 1), Vector3d(9.8, 0, 0)), 90, 1e-9);
    EXPECT_NEAR(tiltErrorDegrees(Vector3d(0, 0, 1), Vector3d(0, 0, -9.8)), 180, 1e-9);
    // Gravity shows on +x: the +X side is up, so the -X side must come up.
    EXPECT_EQ(tiltHint(Vector3d(0, 0, 1), Vector3d(3, 0, 9)), "raise the -X side");
    EXPECT_EQ(tiltHint(Vector3d(0, 0, 1), Vector3d(0, 0, 9.8)), "");
}

TEST(ProgressBar, FillsInProportion) {
    EXPECT_EQ(progressBar(0, 10), "[----------]   0%");
    EXPECT_EQ(progressBar(0.5, 10), "[#####-----]  50%");
    EXPECT_EQ(progressBar(1, 10), "[##########] 100%");
    EXPECT_EQ(progressBar(2, 4), "[####] 100%");
    EXPECT_EQ(progressBar(NAN, 4), "[----]   0%");
}

} // namespace
} // namespace accel::cli
