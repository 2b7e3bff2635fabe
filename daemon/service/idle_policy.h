// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/calibrator_controller.h"
#include "sensor/reading.h"
#include "store/daemon_config.h"

namespace accel {

/*
 * Idle (Sensor.State "idle"): with no readings client, no calibration and
 * no GetReading for idle-timeout, the sensor is turned off; the next use
 * turns it on again, and a GetReading that comes while it is off (or not
 * streaming yet) waits, bounded, for its first sample.  This class decides
 * when, with its own timers; the daemon says who uses the sensor and what
 * its newest reading is, and does what off and on mean (the source
 * suspended or started, the state published) through the hooks.
 */
class IdlePolicy {
public:
    struct Hooks {
        std::function<bool()> inUse;                     // a readings client or a calibration
        std::function<std::optional<Reading>()> reading; // what a GetReading gets now, if any
        std::function<void()> sleep;                     // turn the sensor off: now idle
        // Turn it on again; a GetReading waiting is answered once the daemon
        // says so (answerReadings).
        std::function<void()> wake;
    };
    struct Limits {
        // A GetReading that wakes the sensor waits at most this long for its
        // first sample (the chip's start-up is tens of ms, a refill at most a
        // second); then it gets what hooks.reading() says, nothing as a rule.
        uint64_t readingTimeoutUs = 3'000'000;
        // GetReadings waiting at once; more are answered nothing at once.
        size_t maxReadingWaiters = 256;
    };
    using ReadingDone = CalibratorController::ReadingDone;

    // `config` (its idleTimeoutUs) outlives the policy: the daemon's,
    // reloads included.  Nothing happens before start().
    IdlePolicy(sd_event* event, const DaemonConfig& config, Hooks hooks, Limits limits);
    IdlePolicy(const IdlePolicy&) = delete;
    IdlePolicy& operator=(const IdlePolicy&) = delete;

    // Adds the timers; the idle time starts now (the sensor is on).
    Result<void> start();
    // The timers gone, GetReadings waiting dropped unanswered (the daemon
    // is going, its bus with it); update() does nothing after it.
    void stop();

    // Who uses the sensor may have changed (a client came or went, a
    // calibration started or ended), or idle-timeout did (a reload; 0 wakes
    // the sensor and keeps it on).
    void update();
    // GetReading: hooks.reading() now if there is one; while idle or waking
    // up, once answerReadings() is called or the reading timeout passes;
    // nothing otherwise.  A use either way: the idle time starts again.
    void requestReading(ReadingDone done);
    // The sensor's state is known again (its first samples, the open failed,
    // it was lost): the GetReadings waiting get hooks.reading().
    void answerReadings();

    // Off: the source suspended, until the next use.
    bool idle() const { return idle_; }

private:
    static int onIdleTimer(sd_event_source* s, uint64_t usec, void* userdata) noexcept;
    static int onReadingTimeout(sd_event_source* s, uint64_t usec, void* userdata) noexcept;
    uint64_t nowUs() const;
    void goIdle();
    void wake();

    sd_event* event_;
    const DaemonConfig& config_;
    Hooks hooks_;
    Limits limits_;
    SdEventSourcePtr idleTimer_;      // fires idle-timeout after the last use
    SdEventSourcePtr readingTimeout_; // bounds GetReading's wait for a waking sensor
    bool idle_ = false;
    bool waking_ = false; // woken, the first sample not in yet
    bool wasInUse_ = false;
    uint64_t lastUseUs_ = 0; // CLOCK_MONOTONIC
    std::vector<ReadingDone> readingWaiters_;
};

} // namespace accel
