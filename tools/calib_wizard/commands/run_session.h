// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/calibrate.h"
#include "capture/still_detector.h"
#include "capture/temperature_trend.h"
#include "clients/bus_client.h"
#include "commands/options.h"
#include "views/run_screen.h"
#include "views/summary.h"

namespace accel::cli {

/*
 * One `calib-wizard run`: starts the daemon's wizard, follows it (State,
 * Pose, Progress and the PoseCaptured/PoseRejected signals), shows the
 * person each pose and the live tilt error from GetReading(), forwards the
 * keys (Enter = capture now, r = start over, q = quit), then fits, shows the
 * summary and saves or discards.
 *
 * All decisions about poses are the daemon's; this only shows them.
 */
class RunSession {
public:
    RunSession(BusClient& bus, const Options& options);
    Outcome<void> run();

private:
    Outcome<void> prepare();
    Outcome<void> start();
    Outcome<void> refresh();
    Outcome<void> handleKey(char key, bool& quit);
    Outcome<PoseInfo> describePose(unsigned pose);
    Outcome<void> listPosesLeft();
    // Says the g the run uses and where it comes from; asks when none is set.
    void chooseGravity();
    // After nine poses: three more for an accuracy estimate?  True when added.
    Outcome<bool> offerMorePoses();
    void show();
    void say(const std::string& line);
    Outcome<void> review();
    Outcome<void> exportCapture();
    bool confirmSave();

    BusClient& bus_;
    const Options& options_;
    bool screen_ = false; // redraw a terminal screen; else plain lines
    bool colour_ = false;
    RunSnapshot snapshot_;
    PlainLog plain_;
    std::vector<std::string> shownScreen_;
    std::map<unsigned, PoseInfo> poses_;
    std::set<unsigned> capturedPoses_; // from PoseCaptured, for any order
    GravitySetting gravity_;           // what Start is given (empty: the daemon's)
    bool offeredMore_ = false;         // the three more poses were offered
    StillDetector stillness_;
    TemperatureTrend temperature_;
    std::optional<uint64_t> lastReadingNs_;
    InUse inUse_;
    std::optional<std::string> finished_;
};

} // namespace accel::cli
