// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>

#include <fmt/format.h>

#include "api.h"
#include "clients/bus_client.h"
#include "commands/commands.h"
#include "views/calibration_view.h"
#include "views/output.h"
#include "views/status_view.h"

namespace accel::cli {

namespace {

// The drift watch (docs/dbus-api.md, Sensor.Drift): what the calibration
// reads now at the board's own rests, and what that figure rests on.
void describeDrift(const nlohmann::json& s, std::vector<std::string>& lines) {
    const double drift = field<double>(s, "Drift", std::nan(""));
    const double bound = field<double>(s, "DriftBound", 0);
    if (!std::isfinite(drift)) {
        lines.push_back("  Drift:       not known yet (the board has not rested 2 s since the "
                        "calibration was applied)");
        return;
    }
    const auto orientations = field<uint32_t>(s, "DriftOrientations", 0);
    lines.push_back(fmt::format("  Drift:       {:.2f} mg RMS of |a| - g over {} orientation{} "
                                "({} still periods since {}), bound {:.2f} mg",
                                drift, orientations, orientations == 1 ? "" : "s",
                                field<uint32_t>(s, "DriftStillPeriods", 0),
                                formatTimestampUs(field<uint64_t>(s, "DriftSince", 0)), bound));
    if (std::string advice = field<std::string>(s, "DriftAdvice", ""); !advice.empty())
        lines.push_back("               recalibration advised: " + advice +
                        "; run 'calib-wizard run'");
    else if (drift > bound && orientations < 3)
        lines.push_back("               above the bound in fewer than 3 orientations: not enough "
                        "evidence to advise yet");
}

std::vector<std::string> describe(const Options& options, const nlohmann::json& s,
                                  const nlohmann::json& w, const std::string& owner) {
    std::string state = field<std::string>(s, "State", "unknown");
    std::vector<std::string> lines;
    lines.push_back(fmt::format("accelcald on {}", describeBus(options.bus)));
    lines.push_back(fmt::format("  Sensor:      {} ({}), {}", field<std::string>(s, "Device", "?"),
                                field<std::string>(s, "Uri", "?"), state));
    if (state == "streaming")
        lines.push_back(fmt::format("               {:.1f} Hz, scale {:.9g} m/s^2 per count",
                                    field<double>(s, "SampleRate", 0),
                                    field<double>(s, "Scale", 0)));
    if (field<bool>(s, "Calibrated", false))
        lines.push_back(
            fmt::format("  Calibration: in use since {}, g = {:.5f} m/s^2{}",
                        formatTimestampUs(field<uint64_t>(s, "CalibratedAt", 0)),
                        field<double>(s, "Gravity", 0),
                        field<std::string>(s, "CalibrationId", "").empty()
                            ? ""
                            : " (id " + field<std::string>(s, "CalibrationId", "") + ")"));
    else
        lines.push_back("  Calibration: none (readings are raw); run 'calib-wizard run'");
    if (std::string error = field<std::string>(s, "CalibrationError", ""); !error.empty())
        lines.push_back("               stored calibration ignored: " + error);
    if (field<bool>(s, "Calibrated", false))
        describeDrift(s, lines);
    lines.push_back("  Readings:    " + field<std::string>(s, "ReadingsSocket", "?"));

    for (std::string& line : describeWizard(w, owner))
        lines.push_back(std::move(line));
    return lines;
}

} // namespace

// The one schema (docs/json.md): snake_case, the calibration as show has it.
nlohmann::json statusToJson(const nlohmann::json& s, const nlohmann::json& w,
                            const std::string& owner, const std::string& ownerText) {
    nlohmann::json sensor{{"device", field<std::string>(s, "Device", "")},
                          {"uri", field<std::string>(s, "Uri", "")},
                          {"state", field<std::string>(s, "State", "unknown")},
                          {"sample_rate_hz", field<double>(s, "SampleRate", 0)},
                          {"scale", field<double>(s, "Scale", 0)},
                          {"readings_socket", field<std::string>(s, "ReadingsSocket", "")}};
    nlohmann::json wizard{{"state", field<std::string>(w, "State", "unknown")},
                          {"pose", field<uint32_t>(w, "Pose", 0)},
                          {"pose_count", field<uint32_t>(w, "PoseCount", 0)},
                          {"progress", field<double>(w, "Progress", 0)},
                          {"owner", nullptr},
                          {"last_error", field<std::string>(w, "LastError", "")}};
    if (!owner.empty())
        wizard["owner"] = {{"bus_name", owner}, {"description", ownerText}};
    // The drift watch (Sensor.Drift...): null until the board has rested.
    const double rms = field<double>(s, "Drift", std::nan(""));
    const uint64_t since = field<uint64_t>(s, "DriftSince", 0);
    nlohmann::json drift{{"rms_mg", std::isfinite(rms) ? nlohmann::json(rms) : nullptr},
                         {"still_periods", field<uint32_t>(s, "DriftStillPeriods", 0)},
                         {"orientations", field<uint32_t>(s, "DriftOrientations", 0)},
                         {"since", formatIsoTimestampUs(since)},
                         {"since_us", since},
                         {"bound_mg", field<double>(s, "DriftBound", 0)},
                         {"advice", field<std::string>(s, "DriftAdvice", "")}};
    return {{"sensor", sensor},
            {"calibration", calibrationToJson(calibrationFromSensor(s))},
            {"drift", drift},
            {"wizard", wizard}};
}

std::vector<std::string> describeWizard(const nlohmann::json& w, const std::string& owner) {
    const std::string state = field<std::string>(w, "State", "unknown");
    const std::string error = field<std::string>(w, "LastError", "");
    // LastError outlives its session until the next one starts: once the
    // wizard is idle it is said as the past session's, never as a problem
    // of now.
    if (state == "idle")
        return {error.empty() ? "  Wizard:      idle"
                              : "  Wizard:      idle; the last session ended after: " + error};
    std::vector<std::string> lines{fmt::format("  Wizard:      {}, pose {} of {}, owned by {}",
                                               state, field<uint32_t>(w, "Pose", 0),
                                               field<uint32_t>(w, "PoseCount", 0), owner)};
    if (!error.empty())
        lines.push_back("               last error: " + error);
    return lines;
}

Outcome<void> statusCommand(const Options& options) {
    auto connected = connectAndRead(options.bus, {api::kSensorInterface, api::kWizardInterface});
    if (!connected)
        return std::unexpected(connected.error());
    const nlohmann::json& s = connected->properties.at(api::kSensorInterface);
    const nlohmann::json& w = connected->properties.at(api::kWizardInterface);
    std::string state = field<std::string>(s, "State", "unknown");
    const std::string owner = field<std::string>(w, "Owner", "");
    const std::string ownerText = connected->client->describePeer(owner);
    if (options.json)
        printJson(statusToJson(s, w, owner, ownerText));
    else
        printLines(describe(options, s, w, ownerText));
    if (state == "no-device")
        return failure(ExitCode::NoDevice,
                       "accelcald has no MPU6050. Check the wiring and that the inv_mpu6050 "
                       "driver is loaded (ls /sys/bus/iio/devices/).");
    return {};
}

} // namespace accel::cli
