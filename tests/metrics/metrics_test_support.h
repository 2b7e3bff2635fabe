// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

// What the metrics tests share: a file's whole text, and a fixture with a
// fresh directory of its own under /tmp, removed after each test.
namespace accel::test {

inline std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

class MetricsDirTest : public ::testing::Test {
protected:
    void SetUp() override {
        char pattern[] = "/tmp/accelcal-metrics-XXXXXX";
        ASSERT_NE(mkdtemp(pattern), nullptr);
        root_ = pattern;
    }
    void TearDown() override { std::filesystem::remove_all(root_); }

    std::filesystem::path root_;
};

} // namespace accel::test
