// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * calib-wizard thermal: the offset's drift with temperature, O(T), and the
 * gyro's bias's, b(T), from the same rests (issue 24).  The board
 * rests in one orientation while it warms up or cools down; the recording
 * (thermal_recording.h) keeps one mean of still readings per interval with
 * its die temperature, on disk as it goes, so that --resume continues it
 * after a stop or a reboot.  Once the span is reached (or with --finish) the
 * drift is fitted (fitThermalDrift: per axis linear or quadratic, chosen by
 * held-out error on the recording itself) and stored with the calibration
 * through Sensor.SetThermalDrift, the gyro's through SetGyroThermalDrift
 * (docs/calibration.md, "Thermal compensation").
 */
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <sys/stat.h>

#include "api.h"
#include "capture/temperature_trend.h"
#include "clients/bus_client.h"
#include "clients/readings_client.h"
#include "commands/commands.h"
#include "commands/thermal_averager.h"
#include "commands/thermal_recording.h"
#include "commands/thermal_table.h"
#include "fit/gravity.h"
#include "fit/thermal.h"
#include "views/error_chart.h"
#include "views/output.h"
#include "views/terminal.h"
#include "views/thermal_report.h"

namespace accel::cli {

namespace {

// An interval whose mean differs from the recording's first by more than
// this is another orientation, not drift: the datasheet's worst zero-g
// change over 0-70 degC is 60 mg and its sensitivity change 14 mg at 1 g.
constexpr double kMaxThermalOrientationChange = 100 * kMilliG;

// What the fit needs from accelcald: the calibration's temperature (where
// d(T) is zero) and the device the recording must come from.
struct ThermalTarget {
    std::string device;
    double scale = 0;
    double referenceC = NAN;
    std::string calibrationId;
    std::string socketPath;
};

Outcome<ThermalTarget> readThermalTarget(BusClient& bus) {
    auto properties = bus.allProperties(api::kSensorInterface);
    if (!properties)
        return std::unexpected(properties.error());
    const nlohmann::json& s = *properties;
    if (!field<bool>(s, "Calibrated", false))
        return failure(ExitCode::Failed,
                       "No calibration in use: thermal compensation is stored with one. Run "
                       "'calib-wizard run' first.");
    ThermalTarget target;
    target.device = field<std::string>(s, "Device", "");
    target.scale = field<double>(s, "Scale", 0);
    target.referenceC = field<double>(s, "CalibrationTemperature", NAN);
    target.calibrationId = field<std::string>(s, "CalibrationId", "");
    target.socketPath = field<std::string>(s, "ReadingsSocket", "");
    if (!std::isfinite(target.referenceC))
        return failure(ExitCode::Failed,
                       "The calibration in use has no temperature (it was made before accelcal "
                       "read one, or the device has no temperature channel): calibrate again "
                       "with 'calib-wizard run' first.");
    return target;
}

// The default file's directories, made as needed (a given --recording's
// directory is the caller's to provide).
Outcome<void> makeRecordingDirectory(const std::string& path) {
    for (size_t slash = path.find('/', 1); slash != std::string::npos;
         slash = path.find('/', slash + 1)) {
        const std::string directory = path.substr(0, slash);
        if (::mkdir(directory.c_str(), 0755) < 0 && errno != EEXIST) {
            const int e = errno;
            return failure(e == EACCES || e == EPERM ? ExitCode::NotAuthorized : ExitCode::Failed,
                           fmt::format("Failed to create {}: {}; run as root or give "
                                       "--recording PATH",
                                       directory, std::strerror(e)));
        }
    }
    return {};
}

std::string keptNote(const std::string& path) {
    return fmt::format("the recording is kept in {}: 'calib-wizard thermal --resume' continues "
                       "it, '--finish' fits what it holds",
                       path);
}

class ThermalSession {
public:
    ThermalSession(const Options& options, std::string path)
        : options_(options), path_(std::move(path)) {}

    Outcome<void> run();

private:
    Outcome<void> openStream();
    Outcome<void> record(ThermalRecordingWriter& writer);
    Outcome<void> storeModel(const char* method, const ThermalDrift& d);
    Outcome<void> addInterval(ThermalRecordingWriter& writer, const ThermalInterval& interval);
    Outcome<void> fitAndApply();
    void progress(const std::string& line, bool final = false);
    void note(const std::string& line);
    ThermalProgress snapshot() const;

    const Options& options_;
    std::string path_;
    std::unique_ptr<BusClient> bus_;
    std::optional<ReadingsClient> stream_;
    // The stream's first reading, read to learn whether it has the gyro
    // before the recording is made: recorded first.
    std::optional<ReadingsMessage> firstReading_;
    bool streamHasGyro_ = false; // graw_x/y/z are numbers (protocol minor 4, a gyro)
    bool recordGyro_ = false;    // the recording is accelcal-thermal/2
    ThermalTarget target_;
    ThermalRecordingData data_;
    TemperatureTrend trend_;
    uint64_t orientationRejected_ = 0;
    uint64_t motionDiscarded_ = 0;
    uint64_t droppedReadings_ = 0; // not numbers, beyond 16 g (pose_samples.h)
    bool lineOpen_ = false;        // an updating progress line is on the terminal
    bool misplaced_ = false;
};

void ThermalSession::note(const std::string& line) {
    if (lineOpen_) {
        printText("\n");
        lineOpen_ = false;
    }
    if (options_.json)
        std::fprintf(stderr, "%s\n", escapeControl(line).c_str());
    else
        printLine(line);
}

void ThermalSession::progress(const std::string& line, bool final) {
    // One updating line on a terminal; plain lines in a log or a pipe.
    if (!options_.json && cursorControl()) {
        printText("\r" + line + "\033[K" + (final ? "\n" : ""));
        lineOpen_ = !final;
        return;
    }
    note(line);
}

ThermalProgress ThermalSession::snapshot() const {
    ThermalProgress p;
    p.wantedC = options_.thermal.minSpanC;
    p.intervals = data_.intervals.size();
    p.discarded = motionDiscarded_ + orientationRejected_;
    if (!data_.intervals.empty()) {
        p.temperatureC = data_.intervals.back().temperatureC;
        p.lowC = data_.lowC();
        p.highC = data_.highC();
    }
    p.ratePerMinute = trend_.ratePerMinute();
    return p;
}

Outcome<void> ThermalSession::addInterval(ThermalRecordingWriter& writer,
                                          const ThermalInterval& interval) {
    if (!data_.intervals.empty() &&
        (interval.v - data_.intervals.front().v).norm() > kMaxThermalOrientationChange) {
        ++orientationRejected_;
        if (!misplaced_)
            note(fmt::format("The board rests in another orientation than the recording's "
                             "({:.0f} mg away): put it back as it lay, or start a new "
                             "recording. Waiting.",
                             (interval.v - data_.intervals.front().v).norm() / kMilliG));
        misplaced_ = true;
        return {};
    }
    if (misplaced_)
        note("Back in the recording's orientation: recording.");
    misplaced_ = false;
    if (auto appended = writer.append(interval); !appended)
        return appended;
    data_.intervals.push_back(interval);
    trend_.add(static_cast<int64_t>(interval.timeUs) * 1000, interval.temperatureC);
    progress(formatThermalProgress(snapshot()));
    return {};
}

// The gyro's uncorrected output of an ACCEL line, rad/s; none without one.
std::optional<Vec3> rawGyroOf(const nlohmann::json& reading) {
    const Vec3 g(field<double>(reading, "graw_x", NAN), field<double>(reading, "graw_y", NAN),
                 field<double>(reading, "graw_z", NAN));
    return g.allFinite() ? std::optional<Vec3>(g) : std::nullopt;
}

Outcome<void> ThermalSession::openStream() {
    const std::string socket =
        options_.thermal.socketPath ? *options_.thermal.socketPath : target_.socketPath;
    // Uncorrected V and gyro: the drift is the sensor's, whatever
    // calibration (and gyro bias estimate) is in use.
    auto client =
        ReadingsClient::connect(socket, {.raw = true, .temperature = true, .gyroRaw = true});
    if (!client)
        return std::unexpected(client.error());
    stream_.emplace(std::move(*client));
    installInterruptHandler();
    // Readings before the daemon's WATCH reply are of the view before ours
    // (no raw values): the first after it says what the stream holds.
    bool watched = false;
    for (;;) {
        auto read = stream_->readMessage(interrupted, "the readings socket closed");
        if (!read)
            return std::unexpected(read.error());
        if (!*read)
            return failure(ExitCode::Cancelled, "Interrupted before the first reading");
        if ((*read)->kind == "HELLO" || (*read)->kind == "DEVICE") {
            if (!field<bool>((*read)->json, "temperature", false))
                return failure(ExitCode::NoDevice,
                               "The sensor has no temperature channel (readings socket: "
                               "\"temperature\": false): thermal compensation needs one");
            continue;
        }
        watched = watched || (*read)->kind == "WATCH";
        if ((*read)->kind != "ACCEL" || !watched)
            continue;
        streamHasGyro_ = rawGyroOf((*read)->json).has_value();
        firstReading_ = std::move(**read);
        return {};
    }
}

Outcome<void> ThermalSession::record(ThermalRecordingWriter& writer) {
    note(fmt::format("Recording into {}: leave the board resting in one orientation while it "
                     "warms up or cools down by {:g} degC (power it on cold, or move it "
                     "somewhere warmer or cooler). Ctrl-C stops; the recording is kept.",
                     path_, options_.thermal.minSpanC));

    ThermalAverager averager(options_.thermal.intervalS);
    const std::string closedNote = keptNote(path_); // should the socket close
    while (data_.spanC() < options_.thermal.minSpanC) {
        if (data_.intervals.size() >= kMaxRecordingIntervals) {
            note(fmt::format("The recording holds {} intervals, its limit: fitting what it has.",
                             kMaxRecordingIntervals));
            break;
        }
        std::optional<ReadingsMessage> next = std::move(firstReading_);
        firstReading_.reset();
        if (!next) {
            auto read = stream_->readMessage(interrupted, closedNote);
            if (!read)
                return std::unexpected(read.error());
            if (!*read)
                break;
            next = std::move(**read);
        }
        const ReadingsMessage& message = *next;
        if (message.kind == "HELLO" || message.kind == "DEVICE") {
            if (!field<bool>(message.json, "temperature", false))
                return failure(ExitCode::NoDevice,
                               "The sensor has no temperature channel (readings socket: "
                               "\"temperature\": false): thermal compensation needs one");
            continue;
        }
        if (message.kind != "ACCEL")
            continue;
        const Vec3 v(field<double>(message.json, "raw_x", NAN),
                     field<double>(message.json, "raw_y", NAN),
                     field<double>(message.json, "raw_z", NAN));
        const double celsius = field<double>(message.json, "temp_c", NAN);
        // A /2 recording's reading without its gyro is not one of it: a
        // NaN gyro drops it (the averager counts it).
        const std::optional<Vec3> gyro =
            recordGyro_ ? std::optional<Vec3>(rawGyroOf(message.json).value_or(Vec3::Constant(NAN)))
                        : std::nullopt;
        const auto event = averager.add(field<int64_t>(message.json, "t_ns", 0), v, celsius, gyro);
        if (event == ThermalAverager::Event::Motion) {
            motionDiscarded_ = averager.discarded();
            note("Motion: the interval in progress is discarded; leave the board resting.");
        } else if (event == ThermalAverager::Event::Interval) {
            if (auto added = addInterval(writer, averager.interval()); !added)
                return added;
        }
    }
    droppedReadings_ = averager.droppedReadings();
    if (droppedReadings_ > 0)
        note(fmt::format("Dropped {} readings no sensor gives (not numbers, beyond 16 g, or "
                         "without the gyro the recording has).",
                         droppedReadings_));
    if (lineOpen_)
        progress(formatThermalProgress(snapshot()), true);
    if (data_.spanC() < options_.thermal.minSpanC &&
        data_.intervals.size() < kMaxRecordingIntervals) {
        const std::string message = fmt::format(
            "Stopped at a span of {:.2f} of {:g} degC ({} intervals); {}", data_.spanC(),
            options_.thermal.minSpanC, data_.intervals.size(), keptNote(path_));
        if (options_.json)
            printJson({{"status", "stopped"},
                       {"recording", path_},
                       {"intervals", data_.intervals.size()},
                       {"span_c", data_.spanC()},
                       {"min_span_c", options_.thermal.minSpanC}});
        return failure(ExitCode::Cancelled, message);
    }
    return {};
}

// SetThermalDrift or SetGyroThermalDrift: the same arguments.
Outcome<void> ThermalSession::storeModel(const char* method, const ThermalDrift& d) {
    const double c1[3] = {d.coefficients[0][0], d.coefficients[1][0], d.coefficients[2][0]};
    const double c2[3] = {d.coefficients[0][1], d.coefficients[1][1], d.coefficients[2][1]};
    auto reply = bus_->call(api::kSensorInterface, method, [&](sd_bus_message* m) {
        int r = sd_bus_message_append(m, "ddd", d.referenceC, d.minC, d.maxC);
        if (r >= 0)
            r = sd_bus_message_append_array(m, 'd', c1, sizeof(c1));
        if (r >= 0)
            r = sd_bus_message_append_array(m, 'd', c2, sizeof(c2));
        return r;
    });
    if (!reply)
        return std::unexpected(reply.error());
    return {};
}

Outcome<void> ThermalSession::fitAndApply() {
    std::vector<ThermalSample> samples, gyroSamples;
    samples.reserve(data_.intervals.size());
    for (const ThermalInterval& i : data_.intervals) {
        samples.push_back({i.temperatureC, i.v});
        if (i.gyro)
            gyroSamples.push_back({i.temperatureC, *i.gyro});
    }
    ThermalFitOptions fitOptions;
    fitOptions.minSpanC = options_.thermal.minSpanC;
    auto fit = fitThermalDrift(samples, target_.referenceC, fitOptions);
    if (!fit)
        return failure(ExitCode::Failed, fmt::format("Cannot fit the thermal drift: {}; {}",
                                                     fit.error().message, keptNote(path_)));
    // The gyro's b(T) from the same rests; refused on its own, in words,
    // while the accelerometer's model still applies.
    const GyroThermalOutcome gyro = fitGyroThermal(gyroSamples, target_.referenceC, fitOptions);
    if (!options_.json) {
        printLines(formatThermalFit(*fit, data_.intervals.size()));
        if (gyro.recorded)
            printLines(formatGyroThermal(gyro, data_.intervals.size()));
    }
    printErrorChart(options_.json, "Held-out error per axis", chartBars(*fit));

    bool applied = false, gyroApplied = false;
    if (!options_.thermal.dryRun) {
        if (auto stored = storeModel("SetThermalDrift", fit->drift); !stored) {
            Failure failed = stored.error();
            failed.message += "; the calibration is unchanged, " + keptNote(path_);
            return std::unexpected(failed);
        }
        applied = true;
        if (gyro.fit) {
            if (auto stored = storeModel("SetGyroThermalDrift", gyro.fit->drift); !stored) {
                Failure failed = stored.error();
                failed.message +=
                    "; the accelerometer's model is stored, the gyro's is not, " + keptNote(path_);
                return std::unexpected(failed);
            }
            gyroApplied = true;
        }
    }
    if (options_.json) {
        nlohmann::json out = thermalFitToJson(*fit, data_.intervals.size());
        out["gyro"] = gyroThermalToJson(gyro, data_.intervals.size());
        if (out["gyro"].is_object())
            out["gyro"]["applied"] = gyroApplied;
        out["status"] = "ok";
        out["applied"] = applied;
        out["recording"] = path_;
        out["calibration_id"] = target_.calibrationId;
        out["discarded"] = motionDiscarded_ + orientationRejected_;
        out["dropped_readings"] = droppedReadings_;
        printJson(out);
    } else if (applied) {
        printLine(fmt::format("Stored with calibration {}: readings{} are corrected for the "
                              "die temperature from now on ('calib-wizard show').",
                              target_.calibrationId, gyroApplied ? " and the gyro" : ""));
    } else {
        printLine("Dry run: nothing stored.");
    }
    if (applied) {
        // Done with: a new `thermal` starts afresh; the data stays beside it.
        const std::string done = path_ + ".applied";
        if (std::rename(path_.c_str(), done.c_str()) != 0)
            note(fmt::format("Note: could not rename {} to {}: {}", path_, done,
                             std::strerror(errno)));
    }
    return {};
}

Outcome<void> ThermalSession::run() {
    auto bus = BusClient::connect(options_.bus);
    if (!bus)
        return std::unexpected(bus.error());
    bus_ = std::move(*bus);
    auto target = readThermalTarget(*bus_);
    if (!target)
        return std::unexpected(target.error());
    target_ = std::move(*target);

    if (options_.thermal.finish) {
        auto loaded = loadThermalRecording(path_);
        if (!loaded)
            return std::unexpected(loaded.error());
        data_ = std::move(*loaded);
    } else {
        if (auto opened = openStream(); !opened)
            return opened;
        std::optional<ThermalRecordingWriter> writer;
        if (options_.thermal.resume) {
            auto resumed = ThermalRecordingWriter::resume(path_, data_);
            if (!resumed)
                return std::unexpected(resumed.error());
            writer.emplace(std::move(*resumed));
            note(fmt::format("Resuming {}: {} intervals, {:.2f} to {:.2f} degC.", path_,
                             data_.intervals.size(), data_.lowC(), data_.highC()));
            // A recording keeps its format: its lines are all of one kind.
            recordGyro_ = data_.header.version >= 2;
            if (recordGyro_ && !streamHasGyro_)
                return failure(ExitCode::Failed,
                               fmt::format("{} records the gyro ({}), but the readings socket "
                                           "gives no uncorrected gyro (no gyro, gyroscope = "
                                           "false, or an accelcald before protocol minor 4): "
                                           "--finish fits what it holds",
                                           path_, kThermalRecordingFormatV2));
            if (!recordGyro_ && streamHasGyro_)
                note(fmt::format("{} began without the gyro ({}): it stays so, and only the "
                                 "accelerometer is fitted; a new recording fits the gyro too.",
                                 path_, kThermalRecordingFormat));
        } else {
            recordGyro_ = streamHasGyro_;
            data_.header.version = recordGyro_ ? 2 : 1;
            if (!options_.thermal.recording)
                if (auto made = makeRecordingDirectory(path_); !made)
                    return made;
            data_.header.device = target_.device;
            data_.header.scale = target_.scale;
            data_.header.intervalS = options_.thermal.intervalS;
            data_.header.startedUs =
                static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                          std::chrono::system_clock::now().time_since_epoch())
                                          .count());
            auto created = ThermalRecordingWriter::create(path_, data_.header);
            if (!created)
                return std::unexpected(created.error());
            writer.emplace(std::move(*created));
        }
        if (auto recorded = record(*writer); !recorded)
            return recorded;
    }
    if (data_.partialLineDropped)
        note(fmt::format("Note: the last line of {} was incomplete (a write cut short): "
                         "dropped",
                         path_));
    // A recording is of one device at one full-scale range.
    if (std::abs(data_.header.scale / target_.scale - 1) > 1e-6)
        return failure(ExitCode::BadInput,
                       fmt::format("{} was recorded at a scale of {:.9g} m/s^2 per count, the "
                                   "sensor reads at {:.9g}: another full-scale range",
                                   path_, data_.header.scale, target_.scale));
    if (data_.header.device != target_.device)
        note(fmt::format("Note: {} was recorded on device '{}', the sensor is '{}'", path_,
                         data_.header.device, target_.device));
    return fitAndApply();
}

} // namespace

Outcome<void> thermalCommand(const Options& options) {
    if (options.thermal.fitFile)
        return thermalFitOffline(options);
    ThermalSession session(options, options.thermal.recording ? *options.thermal.recording
                                                              : kDefaultThermalRecording);
    return session.run();
}

} // namespace accel::cli
