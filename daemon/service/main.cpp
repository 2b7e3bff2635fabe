// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * accelcald: reads an MPU6050 through the kernel's inv_mpu6050 IIO driver,
 * runs the calibration wizard over D-Bus, and streams corrected readings
 * on a Unix socket.  See accelcald(8) and docs/dbus-api.md.
 */
#include <csignal>
#include <cstdlib>
#include <cstring>

#include <systemd/sd-daemon.h>
#include <systemd/sd-event.h>

#include "accelcal-config.h"
#include "base/log.h"
#include "base/sd_ptr.h"
#include "sensor/sample_source.h"
#include "service/daemon.h"
#include "service/library_stderr.h"
#include "service/service_options.h"

namespace {

int run(int argc, char** argv) {
    using namespace accel;

    ParsedCommandLine parsed = parseCommandLine(argc, argv);
    if (parsed.exitCode)
        return *parsed.exitCode;
    // Before libiio is first used: its own messages get a priority too.
    prioritizeLibraryStderr();

    Result<DaemonConfig> config = loadEffectiveConfig(parsed.commandLine);
    if (!config) {
        log::error("{}", config.error().message);
        return EXIT_FAILURE;
    }
    if (std::optional<log::Level> level = log::parseLevel(config->logLevel))
        log::setMaxLevel(*level);
    log::info("accelcald {} starting", ACCELCAL_VERSION);

    // Signals arrive through the loop (signalfd), so they must be blocked.
    sigset_t signals;
    sigemptyset(&signals);
    for (int s : {SIGTERM, SIGINT, SIGHUP})
        sigaddset(&signals, s);
    if (sigprocmask(SIG_BLOCK, &signals, nullptr) < 0) {
        log::error("Failed to block signals: {}", strerror(errno));
        return EXIT_FAILURE;
    }

    sd_event* raw = nullptr;
    // A loop of our own, not sd_event_default(): the default one checks at
    // every iteration that it runs in its thread, one gettid() system call
    // per wake-up (docs/benchmarks.md, "wake-up").
    int r = sd_event_new(&raw);
    SdEventPtr event(raw);
    if (r < 0) {
        log::error("Failed to allocate the event loop: {}", strerror(-r));
        return EXIT_FAILURE;
    }
    // SIGTERM and SIGINT end the loop (a NULL handler exits it).
    for (int s : {SIGTERM, SIGINT}) {
        if ((r = sd_event_add_signal(event.get(), nullptr, s, nullptr, nullptr)) < 0) {
            log::error("Failed to watch signal {}: {}", s, strerror(-r));
            return EXIT_FAILURE;
        }
    }
    // WATCHDOG=1 at half of WatchdogSec=, from the loop itself: a hung loop
    // stops the pings and systemd restarts us.
    if ((r = sd_event_set_watchdog(event.get(), 1)) < 0)
        log::warning("Failed to enable the watchdog: {}, ignoring", strerror(-r));

    Result<std::unique_ptr<Daemon>> daemon =
        Daemon::create(event.get(), parsed.commandLine, std::move(*config), openIioSource);
    if (!daemon) {
        log::error("{}", daemon.error().message);
        sd_notifyf(0, "STATUS=%s\nERRNO=%d", daemon.error().message.c_str(), -daemon.error().code);
        return EXIT_FAILURE;
    }

    r = sd_event_loop(event.get());
    if (r < 0) {
        log::error("Failed to run the event loop: {}", strerror(-r));
        return EXIT_FAILURE;
    }
    log::info("accelcald stopping");
    daemon->reset();
    return r == 0 ? EXIT_SUCCESS : r;
}

} // namespace

int main(int argc, char** argv) {
    // Nothing may escape main: report what should never happen and fail.
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        accel::log::error("Failed: unexpected exception: {}", e.what());
    } catch (...) {
        accel::log::error("Failed: unexpected exception");
    }
    return EXIT_FAILURE;
}
