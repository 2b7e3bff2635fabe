// SPDX-License-Identifier: LGPL-2.1-or-later
#include "service/daemon.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <limits>

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <systemd/sd-daemon.h>
#include <systemd/sd-journal.h>

#include "api.h"
#include "base/guard_callback.h"
#include "base/log.h"
#include "fit/gravity.h"
#include "service/config_reload.h"

namespace accel {

namespace {

// MESSAGE_ID of "calibration committed" journal entries (a fixed random id).
constexpr const char* kCalibrationCommittedId = "5f0e3b1c8a9d4e27b6c1d2a3f4e5b6c7";

} // namespace

Daemon::Daemon(sd_event* event, CommandLine commandLine, DaemonConfig config,
               SourceOpener openSource)
    : event_(event), commandLine_(std::move(commandLine)), config_(std::move(config)),
      openSource_(std::move(openSource)),
      calibration_(config_.calibrationPath.empty() ? api::kDefaultCalibrationPath
                                                   : config_.calibrationPath),
      writer_(event), idle_(event, config_,
                            IdlePolicy::Hooks{
                                [this] { return inUse(); },
                                [this] { return latestReading(); },
                                [this] { onIdle(); },
                                [this] { onWake(); },
                            },
                            IdlePolicy::Limits{}),
      drift_(calibration_, config_,
             DriftWatch::Hooks{
                 [this](const DriftStatus& status) {
                     if (bus_)
                         bus_->sensor().setDrift(status);
                 },
                 [this](const std::string& advice) {
                     if (bus_)
                         bus_->sensor().adviseRecalibration(advice);
                 },
                 [this](const CalibrationRecord& record, Completion done) {
                     commitCalibration(record, std::move(done));
                 },
             }),
      gyroBias_(calibration_, config_, [this](const GyroBiasStatus& status) {
          if (bus_)
              bus_->sensor().setGyroBias(status);
      }) {
}

Daemon::~Daemon() {
    sd_notify(0, "STOPPING=1");
    // A store write in progress completes (the file is whole either way);
    // its reply is dropped with the bus.
    writer_.abandon();
    // The source first: no sample may reach a half-destroyed daemon.
    source_.reset();
    idle_.stop(); // GetReadings waiting stay unanswered: the bus goes with the daemon
    bus_.reset();
    session_.reset();
    stream_.reset();
}

Result<std::unique_ptr<Daemon>> Daemon::create(sd_event* event, CommandLine commandLine,
                                               DaemonConfig config, SourceOpener openSource) {
    if (!openSource)
        return fail(-EINVAL, "Failed to start: no sample source");
    std::unique_ptr<Daemon> daemon(
        new Daemon(event, std::move(commandLine), std::move(config), std::move(openSource)));
    if (Result<void> up = daemon->setUp(); !up)
        return std::unexpected(up.error());
    return daemon;
}

Result<void> Daemon::setUp() {
    calibration_.load();

    // The socket, from systemd (socket activation) or our own.
    StreamOptions streamOptions;
    streamOptions.path = config_.socketPath.empty() ? api::kDefaultSocketPath : config_.socketPath;
    streamOptions.maxClients = config_.maxClients;
    if (config_.queueLimitBytes)
        streamOptions.queueLimitBytes = *config_.queueLimitBytes;
    if (config_.stallTimeoutUs)
        streamOptions.stallTimeoutUs = *config_.stallTimeoutUs;
    streamOptions.defaultLatencyMs = config_.latencyMs;
    int fds = sd_listen_fds(1);
    if (fds < 0)
        log::warning("Failed to read the sockets passed by systemd: {}, ignoring", strerror(-fds));
    else if (fds > 1)
        log::warning("Expected one socket from systemd, got {}; using the first", fds);
    if (fds >= 1)
        streamOptions.listenFd = SD_LISTEN_FDS_START;
    Result<std::unique_ptr<StreamServer>> stream = StreamServer::create(event_, streamOptions);
    if (!stream)
        return std::unexpected(stream.error());
    stream_ = std::move(*stream);
    stream_->setDemandListener([this] { onDemand(); });

    session_ = std::make_unique<CalibrationSession>(*this, SessionDefaults{config_.gravity});
    session_->setActivityListener([this] { idle_.update(); });
    Result<std::unique_ptr<BusService>> bus =
        BusService::create(event_, config_.bus, *this, *session_);
    if (!bus)
        return std::unexpected(bus.error());
    bus_ = std::move(*bus);
    publishCalibration();
    publishSensorStatus();

    sd_event_source* hup = nullptr;
    int r = sd_event_add_signal(event_, &hup, SIGHUP, &Daemon::onSighup, this);
    if (r < 0)
        return fail(r, fmt::format("Failed to watch SIGHUP: {}", strerror(-r)));
    sighup_.reset(hup);

    SourceConfig sourceConfig{config_.uri, config_.device, config_.gyroscope};
    source_ = std::make_unique<SourceRunner>(
        event_, [this, sourceConfig] { return openSource(sourceConfig); }, config_.rateHz,
        SourceRunner::Callbacks{
            [this](const SourceInfo& info) { onOpened(info); },
            [this](const std::string& reason, bool unexpected) { onLost(reason, unexpected); },
            [this](std::span<const Sample> samples) { onSamples(samples); },
            [this](const Error& error) { onOpenFailed(error); },
            [this](const SourceInfo& info) { onChanged(info); },
        });
    onDemand(); // the first buffer already has the refill the clients need
    // Streams for idle-timeout after start, READY=1 with samples.
    if (Result<void> idle = idle_.start(); !idle)
        return std::unexpected(idle.error());
    source_->start();
    notifyStatus();
    if (!config_.metricsDirectory.empty()) {
        auto metrics = MetricsExporter::create(event_, config_.metricsDirectory,
                                               [this] { return metricsSnapshot(); });
        if (!metrics)
            return std::unexpected(metrics.error());
        metrics_ = std::move(*metrics);
    }
    return {};
}

Result<std::unique_ptr<SampleSource>> Daemon::openSource(const SourceConfig& config) {
    Result<std::unique_ptr<SampleSource>> source = openSource_(config);
    // Before the source starts: the driver refuses calibbias writes while
    // its buffer runs.
    if (source)
        offsets_.apply(**source);
    return source;
}

bool Daemon::inUse() const {
    return (stream_ && stream_->clientCount() > 0) || (session_ && session_->active());
}

void Daemon::onIdle() {
    // Closing the buffer disables it: no wake-up from the sensor, and the
    // driver's runtime power management may suspend the chip.  Retries of
    // an absent device stop too.
    source_->suspend();
    latest_.reset();
    // The drift watch sees the board only while it streams: a rest in
    // progress ends here, as when the device is lost.
    drift_.endRest();
    gyroBias_.endRest();
    state_ = DeviceState::Idle;
    log::info("Idle: no readings client, calibration or GetReading for {} s; the sensor is off",
              double(config_.idleTimeoutUs) / 1e6);
    publishSensorStatus();
    notifyStatus();
}

void Daemon::onWake() {
    log::info("Waking up: the sensor is needed again");
    // State stays "idle" until the source opened (streaming) or failed.
    source_->start();
}

void Daemon::requestReading(ReadingDone done) {
    idle_.requestReading(std::move(done));
}

double Daemon::localGravity() const {
    // Checked when the configuration was loaded.
    const auto g = config_.gravity.resolve();
    return g && *g ? (*g)->value() : kStandardGravity;
}

void Daemon::onOpened(const SourceInfo& info) {
    device_ = info;
    // Opened is not streaming: a replugged device may open and then deliver
    // nothing.  The first samples make it "streaming" (onSamples).
    state_ = DeviceState::WaitingForSamples;
    calibration_.setDeviceScale(info.scale);
    publishCalibration();
    publishSensorStatus();
    notifyStatus();
}

void Daemon::onChanged(const SourceInfo& info) {
    // The measured rate, not the reported one, is what clients get
    // (SampleRate, the socket's DEVICE line, STATUS=).
    device_ = info;
    publishSensorStatus();
    notifyStatus();
}

void Daemon::onOpenFailed(const Error& error) {
    // Absent is the normal case of a board without the sensor (yet); a
    // device that is there but cannot be used is an error worth showing.
    const DeviceState state =
        error.code == -ENODEV || error.code == -ENOENT ? DeviceState::NoDevice : DeviceState::Error;
    idle_.answerReadings(); // GetReadings that woke it get NoDevice
    if (state_ == state)
        return;
    state_ = state;
    publishSensorStatus();
    notifyStatus();
}

void Daemon::onLost(const std::string& reason, bool unexpected) {
    state_ = DeviceState::NoDevice;
    latest_.reset();
    // A rest in progress ends with the stream (the board may move unseen).
    drift_.endRest();
    gyroBias_.endRest();
    idle_.answerReadings();
    bus_->sensor().setTemperature(std::numeric_limits<double>::quiet_NaN());
    // A planned reopen (a new rate, a reload) is no fault worth a warning.
    if (unexpected)
        log::warning("No device: {}", reason);
    else
        log::info("Sensor closed: {}", reason);
    publishSensorStatus();
    notifyStatus();
}

Correction Daemon::correction() const {
    Correction correction;
    correction.scale = device_ ? device_->scale : 0;
    correction.model = calibration_.model();
    if (config_.applyMountMatrix && device_)
        correction.mountMatrix = &device_->mountMatrix;
    correction.gyroScale = device_ && device_->gyro ? device_->gyroScale : 0;
    correction.gyroBias = gyroBias_.bias(); // the rests' estimate, or the calibration's
    correction.gyroThermal = gyroBias_.thermal();
    correction.gyroBiasTemperatureC = gyroBias_.biasTemperatureC();
    if (const auto& active = calibration_.active(); active && active->thermal) {
        correction.thermal = &*active->thermal;
        correction.calibrationTemperatureC =
            active->temperatureC.value_or(std::numeric_limits<double>::quiet_NaN());
    }
    // The calibration's T K: the bias in use (refined or not) comes off under it.
    if (const auto& active = calibration_.active(); active && active->gyro && active->gyro->axes)
        correction.gyroAxes = active->gyro->axes->matrix();
    return correction;
}

void Daemon::onSamples(std::span<const Sample> samples) {
    if (samples.empty())
        return;
    readings_.clear();
    const Correction current = correction();
    for (const Sample& sample : samples)
        readings_.push_back(current.apply(sample, ++seq_));
    latest_ = samples.back();
    // The device is up once its data flows, not merely once it opened: first,
    // so that what follows (GetReadings that woke it) sees it streaming.
    const bool started = state_ == DeviceState::WaitingForSamples;
    if (started) {
        state_ = DeviceState::Streaming;
        publishSensorStatus();
    }
    bus_->sensor().setTemperature(latest_->temperatureC);
    session_->feed(samples);
    drift_.watch(readings_);
    gyroBias_.watch(readings_, current.gyroBias, current.gyroAxes);
    idle_.answerReadings(); // GetReadings that woke the sensor
    if (started || !ready_)
        notifyStatus();
    // The clients last: a send() wakes a client, which often runs at once on
    // this CPU, and what is left of the refill would then run after it,
    // with its caches gone.  The work above is a few microseconds.
    stream_->publish(readings_);
}

void Daemon::onDemand() {
    if (!source_ || !stream_)
        return;
    // The sensor's refill follows the most demanding client's latency.
    source_->setRefillLatency(stream_->refillLatency());
    idle_.update(); // a first client wakes the sensor, the last one leaving starts the idle time
}

std::optional<Reading> Daemon::latestReading() const {
    // Corrected now, with the calibration in effect now: a Save or Reset
    // shows in the very next GetReading.
    if (!latest_ || state_ != DeviceState::Streaming)
        return std::nullopt;
    return correction().apply(*latest_, seq_);
}

void Daemon::commitCalibration(const CalibrationRecord& fitted, Completion done) {
    if (Result<void> valid = calibration_.check(fitted); !valid)
        return done(std::unexpected(valid.error()));
    // The store first, the registers after: a failed write leaves both as
    // they were, and until the registers are written the new record is
    // applied with the O that is right for what they hold.
    storeAndApply(offsets_.place(fitted), "stored", std::move(done));
}

void Daemon::restoreCalibration(const std::string& id, Completion done) {
    Result<CalibrationRecord> record = findHistory(calibrationHistory(), id);
    if (!record)
        return done(std::unexpected(record.error()));
    // As it was stored: its O already fits the registers it records.
    if (Result<void> valid = calibration_.check(*record); !valid)
        return done(std::unexpected(valid.error()));
    storeAndApply(*record, "restored from the history", std::move(done));
}

HistoryListing Daemon::calibrationHistory() const {
    HistoryListing listing = listHistory(calibration_.historyDirectory());
    for (const std::string& problem : listing.problems)
        log::warning("Skipping a history entry: {}", problem);
    return listing;
}

void Daemon::storeAndApply(const CalibrationRecord& record, std::string how, Completion done) {
    writeStore(
        [path = calibration_.path(), limit = config_.historyLimit, previous = calibration_.stored(),
         record] { return CalibrationState::replaceStore(path, limit, previous, record); },
        [this, record, how = std::move(how)] {
            calibration_.adopt(record);
            // A structured event, like timedated's: found with
            // journalctl MESSAGE_ID=<kCalibrationCommittedId>.
            sd_journal_send("MESSAGE=Calibration %s %s in %s and applied", record.id.c_str(),
                            how.c_str(), calibration_.path().c_str(), "MESSAGE_ID=%s",
                            kCalibrationCommittedId, "PRIORITY=5", "ACCELCAL_CALIBRATION_ID=%s",
                            record.id.c_str(), "ACCELCAL_METHOD=%s", record.method.c_str(),
                            nullptr);
            log::notice("Calibration {} {} in {} and applied", record.id, how, calibration_.path());
            if (source_->streaming() && offsets_.stale())
                source_->restart(config_.rateHz);
        },
        "the previous calibration stays in effect", std::move(done));
}

void Daemon::writeStore(BackgroundTask::Work write, std::function<void()> adopt,
                        const char* keptOnFailure, Completion done) {
    Result<void> started =
        writer_.run(std::move(write), [this, adopt = std::move(adopt), keptOnFailure,
                                       done = std::move(done)](Result<void> written) {
            if (written) {
                adopt();
                publishCalibration();
                notifyStatus();
            } else {
                log::error("{}; {}", written.error().message, keptOnFailure);
            }
            done(std::move(written));
        });
    if (!started)
        done(std::unexpected(started.error()));
}

void Daemon::resetCalibration(Completion done) {
    // The factory values back first, while the store still says what the
    // registers were set to: if this or the removal fails, readings stay
    // right.  A device that is not streaming gets them when it is back
    // (OffsetRegisterPolicy::wanted() without a record).
    if (source_->streaming() && offsets_.offFactory()) {
        // Poses captured so far were in other counts.
        if (!session_->saving())
            session_->abandon("the chip's offset registers go back to their factory values");
        offsets_.restoreFactory([this] { source_->restart(config_.rateHz); });
        if (!offsets_.atFactory()) // unknown counts as not: the reopen may have failed
            return done(fail(ErrorKind::Failed,
                             "Failed to reset: the chip's offset registers could not be put back "
                             "to their factory values (see the log); the calibration stays in "
                             "effect"));
        log::notice("Offset registers back to their factory values {}",
                    formatOffsetRegisters(*offsets_.factory()));
    }
    writeStore(
        [path = calibration_.path(), limit = config_.historyLimit,
         previous = calibration_.stored()] {
            return CalibrationState::removeStoreKeeping(path, limit, previous);
        },
        [this] {
            calibration_.adoptIdentity();
            log::notice("Calibration reset to identity; {} removed (kept in the history)",
                        calibration_.path());
        },
        "the calibration stays in effect", std::move(done));
}

void Daemon::setThermalDrift(ThermalSensor sensor, std::optional<ThermalDrift> drift,
                             Completion done) {
    const std::optional<CalibrationRecord>& active = calibration_.active();
    if (!active)
        return done(fail(ErrorKind::InvalidState,
                         "No calibration in effect to attach a thermal drift to: "
                         "calibrate first (calib-wizard run)"));
    // The same record with O(T) (or the gyro's b(T)) added or removed: a new
    // store write, atomic as every other, the previous file kept on failure.
    CalibrationRecord record = *active;
    (sensor == ThermalSensor::Gyroscope ? record.gyroThermal : record.thermal) = std::move(drift);
    // A drift the store would refuse is the caller's mistake (InvalidArgs);
    // a write that fails after this is the store's.
    if (Result<void> valid = calibration_.check(record); !valid)
        return done(fail(ErrorKind::InvalidArgs, valid.error().message));
    commitCalibration(record, std::move(done));
}

void Daemon::publishCalibration() {
    CalibrationStatus status = calibration_.status(localGravity());
    // What a session started without g uses (SessionDefaults), so that a
    // client can say it before the first pose; a value wins (the config's rule).
    status.configuredGravity = localGravity();
    status.gravitySource = config_.gravity.value         ? "value"
                           : config_.gravity.latitudeDeg ? "location"
                                                         : "standard";
    if (bus_)
        bus_->sensor().setCalibration(status);
    drift_.follow(status);
    gyroBias_.follow(); // the calibration's [gyro], a reloaded refine-gyro-bias
    // Only the calibration part: the device part comes from
    // publishSensorStatus(), so clients never see the two disagree.
    if (stream_)
        stream_->setCalibration(status.calibrated, status.id);
}

void Daemon::publishSensorStatus() {
    SensorStatus status;
    status.state = state_;
    status.uri = device_ ? device_->uri : config_.uri;
    status.device = device_ ? device_->device : config_.device;
    status.sampleRate = device_ ? device_->rateHz : 0;
    status.scale = device_ ? device_->scale : 0;
    status.readingsSocket = stream_ ? stream_->path() : std::string();
    if (bus_)
        bus_->sensor().setStatus(status);
    // A new scale abandons a running session (the session decides).
    if (session_)
        session_->setDevice(deviceOpen(state_) && device_
                                ? std::optional<SessionDevice>(SessionDevice{
                                      device_->device, device_->scale, device_->rateHz,
                                      device_->gyro ? device_->gyroScale : 0})
                                : std::nullopt);
    if (stream_) {
        if (device_)
            stream_->setDevice(device_->device, device_->rateHz, device_->temperature,
                               device_->gyro);
        // Clients get a DEVICE line saying "no-device" rather than silence.
        stream_->setState(std::string(deviceStateName(state_)));
    }
}

void Daemon::notifyStatus() {
    std::string status;
    if (state_ == DeviceState::Streaming)
        status = fmt::format("Streaming {} at {} Hz, {}", device_->device, device_->rateHz,
                             calibration_.active() ? "calibrated" : "uncalibrated");
    else if (state_ == DeviceState::Idle)
        status = "Idle: nobody reads the sensor, it is off";
    else if (state_ == DeviceState::WaitingForSamples)
        status = fmt::format("Waiting for the first samples from {}", device_->device);
    else
        status = fmt::format("Waiting for the sensor: {}", source_ ? source_->lastError() : "");
    // READY=1 once the bus name and the socket are up and the sensor's state
    // is known: streaming once its first samples arrived, or no-device /
    // error after the first attempt to open it.  A board without the sensor
    // is a state the daemon serves (Sensor.State, the socket's DEVICE line),
    // not a start that never finishes: waiting for the device would make
    // D-Bus and socket activation time out and Restart= loop.
    const bool sensorKnown = state_ == DeviceState::Streaming ? bool(latest_)
                             : state_ == DeviceState::WaitingForSamples
                                 ? false
                                 : source_ != nullptr || idle_.idle();
    if (!ready_ && sensorKnown && bus_ && stream_) {
        ready_ = true;
        sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
        log::info("Ready: {}", status);
    } else {
        sd_notifyf(0, "STATUS=%s", status.c_str());
    }
}

int Daemon::onSighup(sd_event_source*, const struct signalfd_siginfo*, void* userdata) noexcept {
    auto* self = static_cast<Daemon*>(userdata);
    return guardCallback("SIGHUP", [&] {
        self->reload();
        return 0;
    });
}

void Daemon::reload() {
    sd_notify(0, "RELOADING=1");
    Result<DaemonConfig> loaded = loadEffectiveConfig(commandLine_);
    if (!loaded) {
        log::error("Failed to reload the configuration, keeping the running one: {}",
                   loaded.error().message);
        sd_notify(0, "READY=1");
        return;
    }
    // What needs a new socket, bus or device connection is applied at the
    // next start; the rest now.
    ConfigReload next = reloadConfig(config_, std::move(*loaded));
    if (!next.deferred.empty())
        log::notice("Changes to {} take effect at the next start", fmt::join(next.deferred, ", "));
    if (std::optional<log::Level> level = log::parseLevel(next.config.logLevel))
        log::setMaxLevel(*level);
    const bool rateChanged = next.config.rateHz != config_.rateHz;
    config_ = std::move(next.config);
    stream_->setDefaultLatency(config_.latencyMs);
    session_->setDefaults(SessionDefaults{config_.gravity});
    calibration_.load();
    publishCalibration();
    // A new rate, or registers that should hold something else now (the
    // setting turned on or off, the store edited); while idle, applied when
    // it wakes.
    if (rateChanged && idle_.idle())
        source_->setRate(config_.rateHz);
    else if (rateChanged || (source_->streaming() && offsets_.stale()))
        source_->restart(config_.rateHz);
    idle_.update(); // a new idle-timeout
    log::info("Configuration reloaded");
    sd_notify(0, "READY=1");
    notifyStatus();
}

} // namespace accel
