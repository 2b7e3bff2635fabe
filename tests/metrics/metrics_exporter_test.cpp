// SPDX-License-Identifier: LGPL-2.1-or-later
// The exporter on a real sd-event loop: it writes at once and again at each
// tick, survives a directory that fails, and removes its file when it goes.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "metrics/metrics_exporter.h"
#include "metrics_test_support.h"

namespace accel {
namespace {

namespace fs = std::filesystem;

using test::readFile;

// The shared fixture's directory, removed after each test even when an
// assertion ends it early.
class MetricsExporterTest : public test::MetricsDirTest {};

TEST_F(MetricsExporterTest, WritesEachTickRecoversAndRemovesItsFile) {
    const fs::path dir = root_ / "metrics";
    sd_event* raw = nullptr;
    ASSERT_GE(sd_event_new(&raw), 0);
    SdEventPtr event(raw);

    int collected = 0;
    auto exporter = MetricsExporter::create(
        event.get(), dir,
        [&] {
            MetricsSnapshot s;
            s.state = "streaming";
            s.clients = uint64_t(++collected);
            return s;
        },
        1000, std::string());
    ASSERT_TRUE(exporter) << exporter.error().message;
    // The directory is missing: ticks fail, the loop goes on.
    while (collected < 3)
        ASSERT_GE(sd_event_run(event.get(), UINT64_MAX), 0);
    EXPECT_FALSE(fs::exists(dir / "accelcal.prom"));

    fs::create_directory(dir);
    while (!fs::exists(dir / "accelcal.prom"))
        ASSERT_GE(sd_event_run(event.get(), UINT64_MAX), 0);
    const int before = collected;
    while (collected < before + 2)
        ASSERT_GE(sd_event_run(event.get(), UINT64_MAX), 0);
    const std::string text = readFile(dir / "accelcal.prom");
    EXPECT_NE(text.find("accelcal_clients "), std::string::npos);
    EXPECT_NE(text.find("accelcal_start_time_seconds 1"), std::string::npos) << text;

    exporter->reset();
    EXPECT_FALSE(fs::exists(dir / "accelcal.prom")) << "a stopped daemon leaves no stale state";
}

TEST_F(MetricsExporterTest, CountsItsStartsInTheRuntimeDirectory) {
    const fs::path dir = root_ / "metrics", run = root_ / "run";
    fs::create_directory(dir);
    fs::create_directory(run);
    sd_event* raw = nullptr;
    ASSERT_GE(sd_event_new(&raw), 0);
    SdEventPtr event(raw);
    for (int restarts = 0; restarts < 2; ++restarts) {
        auto exporter = MetricsExporter::create(
            event.get(), dir, [] { return MetricsSnapshot{}; }, 1000, run);
        ASSERT_TRUE(exporter) << exporter.error().message;
        ASSERT_TRUE((*exporter)->writeNow());
        EXPECT_NE(readFile(dir / "accelcal.prom")
                      .find("\naccelcal_restarts_total " + std::to_string(restarts) + "\n"),
                  std::string::npos)
            << readFile(dir / "accelcal.prom");
    }
    // Not counted (no runtime directory): left out.
    auto uncounted = MetricsExporter::create(
        event.get(), dir, [] { return MetricsSnapshot{}; }, 1000, std::string());
    ASSERT_TRUE(uncounted && (*uncounted)->writeNow());
    EXPECT_EQ(readFile(dir / "accelcal.prom").find("accelcal_restarts_total"), std::string::npos);
    EXPECT_EQ(readFile(run / "starts"), "2\n");
    uncounted->reset();
    // By default, where systemd says (what accelcald does).
    ASSERT_EQ(setenv("RUNTIME_DIRECTORY", run.c_str(), 1), 0);
    auto systemd = MetricsExporter::create(event.get(), dir, [] { return MetricsSnapshot{}; });
    ASSERT_EQ(unsetenv("RUNTIME_DIRECTORY"), 0);
    ASSERT_TRUE(systemd && (*systemd)->writeNow());
    EXPECT_NE(readFile(dir / "accelcal.prom").find("\naccelcal_restarts_total 2\n"),
              std::string::npos);
    systemd->reset();
}

} // namespace
} // namespace accel
