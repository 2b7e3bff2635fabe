// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <systemd/sd-event.h>

#include "base/result.h"
#include "base/sd_ptr.h"
#include "bus/bus_service.h"
#include "bus/calibrator_controller.h"
#include "drift/drift_estimator.h"
#include "metrics/metrics_exporter.h"
#include "sensor/correction.h"
#include "service/background_task.h"
#include "service/calibration_state.h"
#include "service/drift_watch.h"
#include "service/gyro_bias_watch.h"
#include "service/idle_policy.h"
#include "service/offset_register_policy.h"
#include "service/service_options.h"
#include "service/source_runner.h"
#include "session/calibration_session.h"
#include "store/daemon_config.h"
#include "stream/stream_server.h"

namespace accel {

/*
 * accelcald: one sd-event loop that ties the sensor, the calibration, the
 * readings socket and the D-Bus face together.  Every sample goes
 * source -> A = S (V - O) -> socket clients, raw to the calibration
 * session, and corrected to the drift watch; the calibration in effect is
 * swapped on the loop, so a new one applies from the next sample on (and
 * the drift watch starts afresh with it).
 */
class Daemon final : public CalibratorController {
public:
    // Opens the sample source for the configured uri and device: the libiio
    // one in accelcald (openIioSource), a scripted one in the tests.
    using SourceOpener = std::function<Result<std::unique_ptr<SampleSource>>(const SourceConfig&)>;

    static Result<std::unique_ptr<Daemon>> create(sd_event* event, CommandLine commandLine,
                                                  DaemonConfig config, SourceOpener openSource);
    ~Daemon() override;

    // CalibratorController
    std::optional<Reading> latestReading() const override;
    void requestReading(ReadingDone done) override;
    void commitCalibration(const CalibrationRecord& fitted, Completion done) override;
    void resetCalibration(Completion done) override;
    void setThermalDrift(ThermalSensor sensor, std::optional<ThermalDrift> drift,
                         Completion done) override;
    HistoryListing calibrationHistory() const override;
    std::vector<DriftPoint> driftHistory() const override { return drift_.trail().points(); }
    void restoreCalibration(const std::string& id, Completion done) override;

private:
    Daemon(sd_event* event, CommandLine commandLine, DaemonConfig config, SourceOpener openSource);

    Result<void> setUp();
    Result<std::unique_ptr<SampleSource>> openSource(const SourceConfig& config);
    void onOpened(const SourceInfo& info);
    void onLost(const std::string& reason, bool unexpected);
    void onOpenFailed(const Error& error);
    void onChanged(const SourceInfo& info);
    void onSamples(std::span<const Sample> samples);
    void onDemand();
    // A readings client or a calibration: the sensor must stay on.
    bool inUse() const;
    // The idle policy turns the sensor off (Sensor.State "idle") and on.
    void onIdle();
    void onWake();
    Correction correction() const;
    void reload();
    static int onSighup(sd_event_source* s, const struct signalfd_siginfo* si,
                        void* userdata) noexcept;

    // Writes `record` as the store (the one in use kept in the history),
    // then applies it; `how` says in the log where it came from.
    void storeAndApply(const CalibrationRecord& record, std::string how, Completion done);
    // One store write off the loop (`write`), then, on the loop: `adopt` and
    // the new calibration published if it succeeded, the log saying what
    // stays in effect (`keptOnFailure`) if not; `done` gets its result.
    void writeStore(BackgroundTask::Work write, std::function<void()> adopt,
                    const char* keptOnFailure, Completion done);
    double localGravity() const;
    void publishCalibration();
    void publishSensorStatus();
    void notifyStatus();

    sd_event* event_;
    CommandLine commandLine_;
    DaemonConfig config_;
    SourceOpener openSource_;
    CalibrationState calibration_;
    OffsetRegisterPolicy offsets_{calibration_, config_}; // the chip's calibbias registers
    BackgroundTask writer_;                               // store writes, off the loop
    std::unique_ptr<StreamServer> stream_;
    std::unique_ptr<CalibrationSession> session_; // outlives bus_, its D-Bus face
    std::unique_ptr<BusService> bus_;
    std::unique_ptr<SourceRunner> source_;
    SdEventSourcePtr sighup_;
    // When the sensor goes off and on again, and GetReading's wait for it.
    IdlePolicy idle_;

    DeviceState state_ = DeviceState::NoDevice;
    std::optional<SourceInfo> device_;
    std::optional<Sample> latest_; // newest sample, corrected on demand
    uint64_t seq_ = 0;
    std::vector<Reading> readings_; // reused per batch
    // Always on while a calibration applies: it takes the samples that flow
    // and never asks for any (it keeps no buffer awake).
    DriftWatch drift_;
    // The gyro's bias from the same rests, and which bias is subtracted.
    GyroBiasWatch gyroBias_;
    bool ready_ = false;

    // metrics-dir: the state for a dashboard (daemon_metrics.cpp), last so first gone.
    MetricsSnapshot metricsSnapshot() const;
    std::unique_ptr<MetricsExporter> metrics_;
};

} // namespace accel
