// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/run_session.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include "api.h"
#include "commands/commands.h"
#include "commands/gravity_choice.h"
#include "views/calibration_view.h"
#include "views/gyro_summary.h"
#include "views/output.h"
#include "views/pose_drawing.h"
#include "views/prompt.h"
#include "views/terminal.h"

namespace accel::cli {

namespace {

using Clock = std::chrono::steady_clock;

// Properties and a reading are fetched this often: enough for the tilt to
// follow a hand, cheap for the daemon.
constexpr auto kRefreshInterval = std::chrono::milliseconds(150);
// The daemon's reasons are sentences of their own; inside ours they lose
// their full stop, so that no message ends in "..".
std::string withoutFullStop(std::string text) {
    while (!text.empty() && (text.back() == '.' || text.back() == ' '))
        text.pop_back();
    return text;
}

} // namespace

RunSession::RunSession(BusClient& bus, const Options& options)
    : bus_(bus), options_(options),
      screen_(cursorControl() && !options.json && !options.run.yes && !options.run.no),
      colour_(screen_ && colourWanted()) {
    snapshot_.keys = !options.run.yes && !options.run.no && stdinIsTerminal();
}

void RunSession::say(const std::string& line) {
    // With --json, stdout carries only the result document.
    FILE* to = options_.json ? stderr : stdout;
    // On a terminal (TERM=dumb too), wrapped at spaces rather than cut by it.
    std::vector<std::string> lines;
    auto size = terminalSize();
    bool wrap = size && isatty(fileno(to));
    for (size_t start = 0;;) {
        size_t end = line.find('\n', start);
        std::string part = line.substr(start, end == std::string::npos ? end : end - start);
        if (wrap)
            for (std::string& piece : wrapText(part, size->columns))
                lines.push_back(std::move(piece));
        else
            lines.push_back(std::move(part));
        if (end == std::string::npos)
            break;
        start = end + 1;
    }
    for (const std::string& part : lines)
        std::fprintf(to, "%s\n", part.c_str());
    std::fflush(to);
}

Outcome<void> RunSession::prepare() {
    auto state = bus_.stringProperty(api::kSensorInterface, "State");
    if (!state)
        return std::unexpected(state.error());
    if (*state != "streaming")
        return failure(ExitCode::NoDevice,
                       fmt::format("accelcald's sensor is '{}', not streaming. Check that the "
                                   "MPU6050 is connected and the inv_mpu6050 driver is loaded "
                                   "(ls /sys/bus/iio/devices/), then try again.",
                                   *state));

    auto calibrated = bus_.boolProperty(api::kSensorInterface, "Calibrated");
    auto matrix = bus_.doublesProperty(api::kSensorInterface, "Matrix");
    auto offset = bus_.doublesProperty(api::kSensorInterface, "Offset");
    if (!calibrated || !matrix || !offset)
        return failure(ExitCode::Failed, "Failed to read the calibration in use");
    inUse_.calibrated = *calibrated;
    if (auto model = modelFromArrays(*matrix, *offset); model && *calibrated)
        inUse_.model = *model;

    // Subscribed before Start, so that no event of this run is missed.
    auto subscribed =
        bus_.onSignal(api::kWizardInterface, "PoseRejected", [this](sd_bus_message* m) {
            uint32_t pose = 0;
            const char* reason = nullptr;
            if (sd_bus_message_read(m, "us", &pose, &reason) >= 0)
                snapshot_.message = fmt::format(
                    "Pose {} rejected: {}. {}", pose,
                    withoutFullStop(reason ? reason : "no reason given"),
                    options_.run.anyOrder ? "Rest the board in a pose still to do."
                                          : "Try again: hold it as drawn and keep it still.");
        });
    if (subscribed)
        subscribed =
            bus_.onSignal(api::kWizardInterface, "PoseCaptured", [this](sd_bus_message* m) {
                uint32_t pose = 0;
                if (sd_bus_message_read(m, "u", &pose) >= 0) {
                    snapshot_.captured++;
                    capturedPoses_.insert(pose);
                    snapshot_.message = fmt::format("Pose {} captured.", pose);
                }
            });
    if (subscribed)
        subscribed = bus_.onSignal(api::kWizardInterface, "Finished", [this](sd_bus_message* m) {
            int ok = 0;
            const char* message = nullptr;
            if (sd_bus_message_read(m, "bs", &ok, &message) >= 0 && !ok)
                finished_ = message ? message : "";
        });
    return subscribed;
}

Outcome<void> RunSession::start() {
    nlohmann::json request{{"poses", options_.run.poses},
                           {"auto", true},
                           {"order", options_.run.anyOrder ? "any" : "guided"}};
    setIfPresent(request, "seconds", options_.run.seconds);
    const GravitySetting& gravity = gravity_;
    setIfPresent(request, "g", gravity.value);
    setIfPresent(request, "latitude", gravity.latitudeDeg);
    setIfPresent(request, "altitude", gravity.altitudeM);
    auto reply = bus_.call(api::kWizardInterface, "Start",
                           [&](sd_bus_message* m) { return appendVardict(m, request); });
    if (!reply)
        return std::unexpected(reply.error());
    snapshot_.captured = 0;
    capturedPoses_.clear();
    offeredMore_ = false;
    finished_.reset();
    return {};
}

void RunSession::chooseGravity() {
    GravityChoice choice = gravityFromOptions(options_.run.gravity);
    if (choice.origin == GravityOrigin::Standard) {
        auto configured = bus_.doubleProperty(api::kSensorInterface, "ConfiguredGravity");
        auto source = bus_.stringProperty(api::kSensorInterface, "GravitySource");
        if (configured && source)
            if (auto fromConfig = gravityFromConfig(*configured, *source))
                choice = *fromConfig;
    }
    // Asked once, and only of a person: a script gets the standard value
    // and the line that says so.
    if (choice.origin == GravityOrigin::Standard) {
        const bool ask = !options_.run.yes && !options_.run.no && stdinIsTerminal();
        std::string question = gravityQuestion();
        while (ask) {
            std::optional<std::string> answer = askLine(question);
            if (!answer)
                break;
            auto parsed = parseGravityAnswer(*answer);
            if (!parsed) {
                question = "Not used: " + parsed.error() + ": ";
                continue;
            }
            if (*parsed) {
                choice.origin = GravityOrigin::Answer;
                choice.request = **parsed;
                choice.value = gravityFromOptions(choice.request).value;
            }
            break;
        }
        if (choice.origin == GravityOrigin::Standard && !ask)
            choice.whyNotAsked =
                options_.run.yes || options_.run.no
                    ? fmt::format("{} asks nothing", options_.run.yes ? "--yes" : "--no")
                    : "there is no terminal to ask on";
    }
    gravity_ = choice.request;
    snapshot_.gravity = describeGravity(choice);
    say(snapshot_.gravity);
}

Outcome<bool> RunSession::offerMorePoses() {
    // Nine poses fit nine parameters exactly: only more poses can say how
    // accurate the result is.  Offered once, to a person; --yes, --no and
    // scripts keep the design they asked for (documented in calib-wizard(1)).
    if (snapshot_.poseCount != 9 || offeredMore_)
        return false;
    offeredMore_ = true;
    if (options_.run.yes || options_.run.no || !stdinIsTerminal())
        return false;
    show();
    if (!askYesNo("All nine poses captured. Nine poses fit the calibration exactly and cannot "
                  "say how accurate it is: capture three more (about a minute) for an honest "
                  "accuracy estimate? [Y/n] ",
                  std::nullopt, true))
        return false;
    auto reply = bus_.call(api::kWizardInterface, "Extend",
                           [](sd_bus_message* m) { return sd_bus_message_append(m, "u", 12u); });
    if (!reply) {
        if (reply.error().code == ExitCode::Unreachable)
            return std::unexpected(reply.error());
        say("Failed to add poses (" + withoutFullStop(reply.error().message) +
            "): fitting the nine.");
        return false;
    }
    snapshot_.message = "Three more poses, 10 to 12, for the accuracy estimate.";
    shownScreen_.clear(); // the question is on the screen: draw it anew
    return true;
}

Outcome<PoseInfo> RunSession::describePose(unsigned pose) {
    if (auto it = poses_.find(pose); it != poses_.end())
        return it->second;
    auto reply = bus_.call(api::kWizardInterface, "DescribePose",
                           [&](sd_bus_message* m) { return sd_bus_message_append(m, "u", pose); });
    if (!reply)
        return std::unexpected(reply.error());
    const char* label = nullptr;
    const char* instruction = nullptr;
    const void* data = nullptr;
    size_t size = 0;
    if (sd_bus_message_read(reply->get(), "ss", &label, &instruction) < 0 ||
        sd_bus_message_read_array(reply->get(), 'd', &data, &size) < 0 ||
        size != 3 * sizeof(double))
        return failure(ExitCode::Failed, "Failed to parse DescribePose's reply");
    const auto* d = static_cast<const double*>(data);
    PoseInfo info{label, instruction, Vec3(d[0], d[1], d[2])};
    poses_[pose] = info;
    return info;
}

Outcome<void> RunSession::refresh() {
    if (auto processed = bus_.process(); !processed)
        return processed;
    auto state = bus_.stringProperty(api::kWizardInterface, "State");
    auto pose = bus_.uint32Property(api::kWizardInterface, "Pose");
    auto count = bus_.uint32Property(api::kWizardInterface, "PoseCount");
    auto progress = bus_.doubleProperty(api::kWizardInterface, "Progress");
    if (!state)
        return std::unexpected(state.error());
    if (!pose || !count || !progress)
        return failure(ExitCode::Failed, "Failed to read the wizard's properties");
    snapshot_.state = *state;
    snapshot_.pose = *pose;
    snapshot_.poseCount = *count;
    snapshot_.progress = *progress;
    if (*pose > 0) {
        auto info = describePose(*pose);
        if (!info)
            return std::unexpected(info.error());
        snapshot_.poseInfo = *info;
    }

    // The die's temperature and whether it is still warming up (an older
    // daemon has no Temperature: nothing shown).
    if (auto celsius = bus_.doubleProperty(api::kSensorInterface, "Temperature");
        celsius && std::isfinite(*celsius)) {
        temperature_.add(
            std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
                .count(),
            *celsius);
        snapshot_.temperatureC = *celsius;
        snapshot_.temperatureRate = temperature_.ratePerMinute();
        snapshot_.warming = temperature_.changing();
    } else {
        snapshot_.temperatureC.reset();
        snapshot_.temperatureRate.reset();
        snapshot_.warming = false;
    }

    auto reading = bus_.call(api::kSensorInterface, "GetReading");
    double c[3], u[3];
    uint64_t timestamp = 0;
    if (reading && sd_bus_message_read(reading->get(), "(ddd)(ddd)t", &c[0], &c[1], &c[2], &u[0],
                                       &u[1], &u[2], &timestamp) >= 0) {
        // The uncorrected vector: what the pose is judged on before any
        // calibration, the same as the daemon's pose check.
        snapshot_.reading = Vec3(u[0], u[1], u[2]);
        // "Still" is what the daemon's wizard and the fit call still: the
        // one detector, on the readings as they come (a repeat of the last
        // one, with its timestamp, adds nothing).
        if (!lastReadingNs_ || *lastReadingNs_ != timestamp) {
            lastReadingNs_ = timestamp;
            stillness_.add(static_cast<int64_t>(timestamp), {u[0], u[1], u[2]});
        }
        snapshot_.moving = !stillness_.still();
    } else {
        snapshot_.reading.reset();
    }
    // The signals that arrived during those calls (sd-bus queues them while
    // it waits for a reply).  The daemon sends PoseCaptured before the state
    // it leads to, so dispatching them now keeps the captured count and the
    // message in step with the State just read: without it a loaded machine
    // showed "8 of 9 poses captured" beside "All poses captured".
    if (auto processed = bus_.process(); !processed)
        return processed;
    snapshot_.anyOrder = options_.run.anyOrder;
    if (options_.run.anyOrder)
        if (auto listed = listPosesLeft(); !listed)
            return listed;
    return {};
}

Outcome<void> RunSession::listPosesLeft() {
    snapshot_.posesLeft.clear();
    std::optional<unsigned> nearest;
    double nearestDeg = 0;
    for (unsigned n = 1; n <= snapshot_.poseCount; ++n) {
        if (capturedPoses_.contains(n))
            continue;
        auto info = describePose(n);
        if (!info)
            return std::unexpected(info.error());
        snapshot_.posesLeft.push_back(fmt::format("{} {}", n, info->label));
        if (snapshot_.reading) {
            const double deg = tiltErrorDegrees(info->direction, *snapshot_.reading);
            if (!nearest || deg < nearestDeg) {
                nearest = n;
                nearestDeg = deg;
            }
        }
    }
    // On the screen the pose drawn while waiting is the one still to do that
    // the board is nearest to: the daemon captures whichever it rests in.
    if (screen_ && snapshot_.state == "waiting" && nearest) {
        snapshot_.pose = *nearest;
        snapshot_.poseInfo = poses_.at(*nearest);
    }
    return {};
}

void RunSession::show() {
    if (screen_) {
        if (takeResized())
            shownScreen_.clear(); // redraw for the new size even if nothing else changed
        std::vector<std::string> lines =
            renderScreen(snapshot_, terminalSize().value_or(TerminalSize{}), colour_);
        if (lines != shownScreen_) {
            redrawScreen(lines);
            shownScreen_ = std::move(lines);
        }
        return;
    }
    if (auto size = terminalSize(); size && !options_.json)
        plain_.setRows(size->rows);
    for (const std::string& line : plain_.update(snapshot_, Clock::now()))
        say(line);
}

Outcome<void> RunSession::handleKey(char key, bool& quit) {
    switch (key) {
    case '\n':
    case '\r': {
        // Capture now, whatever the stillness detector thinks: the daemon
        // still checks the data and says why if it is not good.
        // In any order, whichever pose the board is in (Capture(0)).
        const unsigned pose = options_.run.anyOrder ? 0 : snapshot_.pose;
        auto reply = bus_.call(api::kWizardInterface, "Capture", [&](sd_bus_message* m) {
            return sd_bus_message_append(m, "u", pose);
        });
        if (!reply) {
            if (reply.error().code == ExitCode::Unreachable)
                return std::unexpected(reply.error());
            snapshot_.message = reply.error().message;
        } else {
            snapshot_.message = pose ? fmt::format("Capturing pose {} now.", pose)
                                     : std::string("Capturing whichever pose the board is in now.");
        }
        return {};
    }
    case 'r':
    case 'R':
        snapshot_.message = "Starting over from the first pose.";
        return start();
    case 'q':
    case 'Q':
    case '\x04':
        quit = true;
        return {};
    default:
        return {};
    }
}

Outcome<void> RunSession::exportCapture() {
    if (auto exported = exportCaptureTo(bus_, *options_.run.exportPath); !exported)
        return exported;
    say("Capture written to " + *options_.run.exportPath);
    return {};
}

bool RunSession::confirmSave() {
    std::optional<bool> preset;
    if (options_.run.yes)
        preset = true;
    else if (options_.run.no)
        preset = false;
    return askYesNo("Save this calibration? It is used at once. [y/N] ", preset);
}

Outcome<void> RunSession::review() {
    auto reply = bus_.call(api::kWizardInterface, "Fit");
    if (!reply) {
        if (options_.run.exportPath)
            (void)exportCapture();
        if (options_.json)
            printJson({{"status", "rejected"}, {"reason", reply.error().message}});
        (void)bus_.call(api::kWizardInterface, "Cancel");
        return failure(reply.error().code,
                       reply.error().message +
                           "\nThe calibration in use is unchanged. Run 'calib-wizard run' "
                           "again, holding each pose still as drawn.");
    }
    // Signals sent before Fit's reply (the last PoseCaptured) are queued
    // behind it: show them before the summary.
    if (auto processed = bus_.process(); !processed)
        return processed;
    show();
    auto result = readVardict(reply->get());
    if (!result)
        return std::unexpected(result.error());
    nlohmann::json report =
        nlohmann::json::parse(field<std::string>(*result, "report", "{}"), nullptr, false);
    if (report.is_discarded() || !report.is_object())
        report = *result; // an older daemon: the a{sv} keys are the report
    if (options_.run.exportPath)
        if (auto exported = exportCapture(); !exported)
            return exported;

    say("");
    for (const std::string& line : formatReport(report, inUse_))
        say(line);
    // The gyro's bias, scale and misalignment from the same run (a daemon
    // from before the scale fit reports the bias alone: not shown here).
    if (const auto gyro = report.find("gyro");
        gyro != report.end() && gyro->is_object() && gyro->contains("verdict"))
        for (const std::string& line : formatGyroReport(*gyro))
            say(line);
    say("");

    bool save = confirmSave();
    nlohmann::json out{{"status", "ok"}, {"saved", save}, {"report", report}};
    if (auto change = changeToJson(report, inUse_))
        out["change"] = *change;
    if (!save) {
        (void)bus_.call(api::kWizardInterface, "Cancel");
        if (options_.json)
            printJson(out);
        return failure(ExitCode::Cancelled, "Discarded: the calibration in use is unchanged.");
    }
    auto saved = bus_.call(api::kWizardInterface, "Save");
    if (!saved)
        return std::unexpected(saved.error());
    auto id = bus_.stringProperty(api::kSensorInterface, "CalibrationId");
    if (id)
        out["calibration_id"] = *id;
    say(fmt::format("Saved{}. accelcald applies the new calibration now; "
                    "'calib-wizard show' prints it.",
                    id && !id->empty() ? " as " + *id : ""));
    if (options_.json)
        printJson(out);
    return {};
}

Outcome<void> RunSession::run() {
    if (auto prepared = prepare(); !prepared)
        return prepared;
    chooseGravity();
    if (auto started = start(); !started)
        return started;
    installInterruptHandler();
    std::optional<KeyboardMode> keyboard;
    if (snapshot_.keys)
        keyboard.emplace();
    bool stdinOpen = snapshot_.keys;

    auto nextRefresh = Clock::now();
    for (;;) {
        if (interrupted()) {
            (void)bus_.call(api::kWizardInterface, "Cancel");
            return failure(ExitCode::Cancelled,
                           "Interrupted: calibration cancelled, the calibration in use is "
                           "unchanged.");
        }
        if (Clock::now() >= nextRefresh) {
            if (auto refreshed = refresh(); !refreshed) {
                // Ctrl-C interrupts a bus call in progress (EINTR): that is
                // the cancel the top of the loop handles, not a failure.
                if (interrupted())
                    continue;
                return refreshed;
            }
            nextRefresh = Clock::now() + kRefreshInterval;
            if (snapshot_.state == "review") {
                auto extended = offerMorePoses();
                if (!extended)
                    return std::unexpected(extended.error());
                if (!*extended)
                    break;
                nextRefresh = Clock::now();
                continue;
            }
            if (snapshot_.state == "failed" || snapshot_.state == "idle") {
                auto why = bus_.stringProperty(api::kWizardInterface, "LastError");
                std::string reason = finished_ ? *finished_ : why ? *why : "";
                return failure(ExitCode::Failed,
                               fmt::format("The calibration stopped ({}){}.", snapshot_.state,
                                           reason.empty() ? "" : ": " + withoutFullStop(reason)));
            }
            show();
        }

        struct pollfd fds[2] = {{bus_.fd(), bus_.events(), 0}, {STDIN_FILENO, POLLIN, 0}};
        auto wait =
            std::chrono::duration_cast<std::chrono::milliseconds>(nextRefresh - Clock::now());
        poll(fds, stdinOpen ? 2 : 1, static_cast<int>(std::max<int64_t>(wait.count(), 0)));
        if (auto processed = bus_.process(); !processed)
            return processed;
        while (stdinOpen) {
            std::optional<char> key = readKey();
            if (!key)
                break;
            if (*key == '\x04' && !keyboard->active()) {
                stdinOpen = false; // end of a non-terminal input: nothing more to read
                break;
            }
            bool quit = false;
            if (auto handled = handleKey(*key, quit); !handled)
                return handled;
            if (quit) {
                (void)bus_.call(api::kWizardInterface, "Cancel");
                return failure(ExitCode::Cancelled,
                               "Quit: calibration cancelled, the calibration in use is "
                               "unchanged.");
            }
            nextRefresh = Clock::now();
        }
    }
    // The last frame, without the keys that no longer apply.
    snapshot_.keys = false;
    show();
    // The keyboard mode stays for the save question: one key, no Enter.
    return review();
}

Outcome<void> runCommand(const Options& options) {
    auto bus = BusClient::connect(options.bus);
    if (!bus)
        return std::unexpected(bus.error());
    RunSession session(**bus, options);
    return session.run();
}

} // namespace accel::cli
