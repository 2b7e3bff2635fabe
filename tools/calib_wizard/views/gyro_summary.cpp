// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/gyro_summary.h"

#include <numbers>

#include <fmt/format.h>

#include "base/text_escape.h"

namespace accel::cli {
namespace {

constexpr double kDegrees = 180 / std::numbers::pi;

double at(const nlohmann::json& v, size_t i) {
    return v.at(i).get<double>();
}

} // namespace

std::vector<std::string> formatGyroReport(const nlohmann::json& gyro) {
    std::vector<std::string> lines;
    lines.push_back("");
    // A recording's (fit --gyro) says what its values were taken as; the
    // live run's (Fit) comes from the device's own scale.
    if (gyro.contains("file_units"))
        lines.push_back(fmt::format("Gyroscope ({} rests, {} moves between them; the file's "
                                    "values taken as {}):",
                                    gyro.at("rests").get<size_t>(), gyro.at("moves").get<size_t>(),
                                    gyro.at("file_units").get<std::string>()));
    else
        lines.push_back(fmt::format("Gyroscope ({} still poses, {} moves between them used):",
                                    gyro.at("rests").get<size_t>(),
                                    gyro.at("moves").get<size_t>()));
    const auto& bias = gyro.at("bias");
    const auto& biasStderr = gyro.at("bias_stderr");
    lines.push_back(fmt::format("  bias         {:+.4f} {:+.4f} {:+.4f} deg/s (+-{:.4f} {:.4f} "
                                "{:.4f})",
                                at(bias, 0) * kDegrees, at(bias, 1) * kDegrees,
                                at(bias, 2) * kDegrees, at(biasStderr, 0) * kDegrees,
                                at(biasStderr, 1) * kDegrees, at(biasStderr, 2) * kDegrees));
    const auto warn = [&] {
        for (const auto& warning : gyro.value("warnings", nlohmann::json::array()))
            lines.push_back("  warning: " + escapeControl(warning.get<std::string>()));
    };
    if (!gyro.contains("scale")) { // too few moves to fit: the verdict says so
        lines.push_back("  scale and misalignment: " +
                        escapeControl(gyro.at("verdict").get<std::string>()));
        warn();
        return lines;
    }
    const auto& scale = gyro.at("scale");
    const auto& scaleStderr = gyro.at("scale_stderr");
    lines.push_back(fmt::format("  scale        {:.5f} {:.5f} {:.5f} (+-{:.2g} {:.2g} {:.2g})",
                                at(scale, 0), at(scale, 1), at(scale, 2), at(scaleStderr, 0),
                                at(scaleStderr, 1), at(scaleStderr, 2)));
    const auto& t = gyro.at("misalignment");
    for (size_t row = 0; row < 3; ++row)
        lines.push_back(fmt::format("  {:<12} {:+.5f} {:+.5f} {:+.5f}",
                                    row == 0 ? "misalignment" : "", at(t.at(row), 0),
                                    at(t.at(row), 1), at(t.at(row), 2)));
    const auto& rotation = gyro.at("rotation_deg");
    lines.push_back(fmt::format("  turned about x {:.0f}, y {:.0f}, z {:.0f} degrees in all",
                                at(rotation, 0), at(rotation, 1), at(rotation, 2)));
    lines.push_back(fmt::format("  gravity turned wrong by {:.2f} degrees RMS over the moves "
                                "fitted ({:.2f} uncorrected)",
                                gyro.at("rms_error_deg").get<double>(),
                                gyro.at("rms_error_uncorrected_deg").get<double>()));
    if (gyro.contains("held_out"))
        lines.push_back(
            fmt::format("  on moves not fitted: {:.2f} degrees RMS ({:.2f} uncorrected, {} moves)",
                        gyro["held_out"].at("rms_error_deg").get<double>(),
                        gyro["held_out"].at("rms_error_uncorrected_deg").get<double>(),
                        gyro["held_out"].at("moves").get<size_t>()));
    for (const auto& what : gyro.at("undetermined"))
        lines.push_back("  undetermined: " + escapeControl(what.get<std::string>()));
    lines.push_back("  scale and misalignment: " +
                    escapeControl(gyro.at("verdict").get<std::string>()));
    warn();
    return lines;
}

} // namespace accel::cli
