// SPDX-License-Identifier: LGPL-2.1-or-later
#include "store/calibration_store.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <random>
#include <set>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "base/file_read.h"
#include "base/number_format.h"
#include "fit/gravity.h"
#include "fit/plausibility.h"
#include "fit/thermal_envelope.h"
#include "store/file_io.h"
#include "store/ini_document.h"

namespace accel {

namespace {

constexpr std::string_view kFormatPrefix = "accelcal-calibration/";
constexpr std::array<const char*, 3> kRowKeys = {"S.row0", "S.row1", "S.row2"};
// The gyro's T, as S: one line per row ([gyro], format /3).
constexpr std::array<const char*, 3> kGyroMisalignmentKeys = {
    "misalignment.row0", "misalignment.row1", "misalignment.row2"};

// Largest calibration file we read: a real one is well under 1 KiB.
constexpr size_t kMaxFileSize = 64 * 1024;

// Strings go into `key = value` lines: inih trims blanks, ';' starts an
// inline comment and a newline would end the line.  Refuse what would not
// read back as written.
bool storable(std::string_view text) {
    if (!text.empty() && (text.front() == ' ' || text.back() == ' '))
        return false;
    for (unsigned char c : text)
        if (c < 0x20 || c == 0x7f || c == ';' || c == '#')
            return false;
    return true;
}

bool storableKey(std::string_view key) {
    if (key.empty() || key.size() > 64)
        return false;
    for (unsigned char c : key)
        if (!std::isalnum(c) && c != '_' && c != '-' && c != '.')
            return false;
    return true;
}

void appendVector(std::string& out, const auto& values) {
    for (Eigen::Index i = 0; i < values.size(); ++i) {
        if (i)
            out += ' ';
        appendDouble(out, values[i]);
    }
}

// "a b c" -> three finite numbers.
Result<Vec3> parseTriple(std::string_view text) {
    const std::vector<std::string_view> words = splitWords(text);
    if (words.size() != 3)
        return fail(-EBADMSG, words.size() > 3
                                  ? std::string("expected 3 numbers, got more")
                                  : fmt::format("expected 3 numbers, got {}", words.size()));
    Vec3 v;
    for (size_t i = 0; i < 3; ++i) {
        auto value = parseDouble(words[i], true);
        if (!value)
            return fail(-EBADMSG, fmt::format("'{}' is not a number", words[i]));
        if (!std::isfinite(*value))
            return fail(-EBADMSG, fmt::format("'{}' is not a finite number", words[i]));
        v[Eigen::Index(i)] = *value;
    }
    return v;
}

Result<double> parseFinite(std::string_view text) {
    auto value = parseDouble(text, true);
    if (!value)
        return fail(-EBADMSG, fmt::format("'{}' is not a number", text));
    if (!std::isfinite(*value))
        return fail(-EBADMSG, fmt::format("'{}' is not a finite number", text));
    return *value;
}

// The format's version (1 to 3), or why it is not one this code reads.
Result<int> checkFormat(std::string_view value) {
    if (value == kCalibrationFormat)
        return 1;
    if (value == kCalibrationFormatV2)
        return 2;
    if (value == kCalibrationFormatV3)
        return 3;
    if (value.starts_with(kFormatPrefix))
        return fail(-EPROTONOSUPPORT,
                    fmt::format("format '{}' is not supported (this accelcal reads '{}', '{}' and "
                                "'{}')",
                                value, kCalibrationFormat, kCalibrationFormatV2,
                                kCalibrationFormatV3));
    return fail(-EBADMSG, fmt::format("'{}' is not an accelcal calibration format", value));
}

// Assigns one of the [gyro] keys of T and K (format /3) to `gyro`; false
// when `entry` is none of them.
Result<bool> assignGyroAxesField(GyroCalibration& gyro, const IniEntry& entry) {
    const auto row =
        std::find(kGyroMisalignmentKeys.begin(), kGyroMisalignmentKeys.end(), entry.key);
    if (entry.key != "scale" && row == kGyroMisalignmentKeys.end())
        return false;
    auto v = parseTriple(entry.value);
    if (!v)
        return fail(v.error().code, fmt::format("{}: {}", entry.key, v.error().message));
    GyroAxes& axes = gyro.axes ? *gyro.axes : gyro.axes.emplace();
    if (row == kGyroMisalignmentKeys.end())
        axes.scale = *v;
    else
        axes.misalignment.row(row - kGyroMisalignmentKeys.begin()) = v->transpose();
    return true;
}

// Assigns one [gyro] key of the file to `gyro`; T and K only in format /3.
Result<void> assignGyroField(GyroCalibration& gyro, const IniEntry& entry, int version) {
    if (entry.key == "bias" || entry.key == "bias_stderr") {
        auto v = parseTriple(entry.value);
        if (!v)
            return fail(v.error().code, fmt::format("{}: {}", entry.key, v.error().message));
        (entry.key == "bias" ? gyro.bias : gyro.biasStderr) = *v;
        return {};
    }
    if (entry.key == "poses") {
        std::optional<long long> n = parseInteger(entry.value);
        if (!n || *n < (long long)kMinGyroPoses || *n > (long long)kMaxGyroPoses)
            return fail(-EBADMSG, fmt::format("poses: '{}' is not a pose count in {}..{}",
                                              entry.value, kMinGyroPoses, kMaxGyroPoses));
        gyro.poses = unsigned(*n);
        return {};
    }
    if (version >= 3) {
        auto axes = assignGyroAxesField(gyro, entry);
        if (!axes)
            return std::unexpected(axes.error());
        if (*axes)
            return {};
    } else if (entry.key == "scale" || entry.key.starts_with("misalignment.")) {
        return fail(-EBADMSG,
                    fmt::format("'{}' in [gyro] needs format {}", entry.key, kCalibrationFormatV3));
    }
    return fail(-EBADMSG, fmt::format("unknown key '{}' in [gyro]", entry.key));
}

// Assigns one [calibration] key of the file to `record`.
Result<void> assignField(CalibrationRecord& record, const IniEntry& entry) {
    const std::string& key = entry.key;
    const std::string& value = entry.value;
    for (size_t row = 0; row < kRowKeys.size(); ++row) {
        if (key == kRowKeys[row]) {
            auto v = parseTriple(value);
            if (!v)
                return fail(v.error(), key);
            record.model.S.row(Eigen::Index(row)) = v->transpose();
            return {};
        }
    }
    if (key == "O") {
        auto v = parseTriple(value);
        if (!v)
            return fail(v.error(), key);
        record.model.O = *v;
    } else if (key == "scale" || key == "gravity") {
        auto v = parseFinite(value);
        if (!v)
            return fail(v.error(), key);
        (key == "scale" ? record.scale : record.gravity) = *v;
    } else if (key == "temperature") {
        auto v = parseFinite(value);
        if (!v)
            return fail(v.error(), key);
        record.temperatureC = *v;
    } else if (key == "created") {
        auto t = parseTimestampUs(value);
        if (!t)
            return fail(-EBADMSG, fmt::format("created: '{}' is not an ISO 8601 UTC time like "
                                              "2026-12-12T10:27:01.123456Z",
                                              value));
        record.createdAtUs = *t;
    } else if (key == "device") {
        record.device = value;
    } else if (key == "method") {
        record.method = value;
    } else if (key == "id") {
        record.id = value;
    } else {
        return fail(-EBADMSG, fmt::format("unknown key '{}' in [calibration]", key));
    }
    return {};
}

/*
 * The two sections of the same model (fit/thermal.h), O(T) of the
 * accelerometer and b(T) of the gyro: one parser, one check, one writer,
 * each with its unit's bounds and datasheet envelope.
 */
struct ThermalSectionSpec {
    const char* name;
    ThermalSensor sensor;
    double maxPerC, maxPerC2; // the largest coefficients stored (SI per degC, per degC^2)
    std::optional<ThermalDrift> CalibrationRecord::*model;
    std::string CalibrationRecord::*refused;
};

const std::array<ThermalSectionSpec, 2> kThermalSections{{
    {"thermal", ThermalSensor::Accelerometer, kMaxThermalDriftPerC, kMaxThermalDriftPerC2,
     &CalibrationRecord::thermal, &CalibrationRecord::thermalRefused},
    {kGyroThermalSection, ThermalSensor::Gyroscope, kMaxGyroThermalDriftPerC,
     kMaxGyroThermalDriftPerC2, &CalibrationRecord::gyroThermal,
     &CalibrationRecord::gyroThermalRefused},
}};

const ThermalSectionSpec* findThermalSection(std::string_view name) {
    for (const ThermalSectionSpec& spec : kThermalSections)
        if (name == spec.name)
            return &spec;
    return nullptr;
}

// Assigns one key of a thermal section (`section` names it in messages).
Result<void> assignThermal(ThermalDrift& drift, const IniEntry& entry, std::string_view section) {
    const std::string& key = entry.key;
    if (key == "reference") {
        auto v = parseFinite(entry.value);
        if (!v)
            return fail(v.error(), key);
        drift.referenceC = *v;
    } else if (key == "range" || key == "c1" || key == "c2") {
        if (key == "range") {
            // Two numbers, low and high.
            const std::string_view text = entry.value;
            const size_t space = text.find_first_of(" \t");
            const size_t next = space == std::string_view::npos
                                    ? std::string_view::npos
                                    : text.find_first_not_of(" \t", space);
            if (next == std::string_view::npos)
                return fail(-EBADMSG, "range: expected 2 numbers (degC)");
            auto lo = parseFinite(text.substr(0, space));
            auto hi = parseFinite(text.substr(next));
            if (!lo || !hi)
                return fail(-EBADMSG, "range: expected 2 numbers (degC)");
            drift.minC = *lo;
            drift.maxC = *hi;
            return {};
        }
        auto v = parseTriple(entry.value);
        if (!v)
            return fail(v.error(), key);
        for (int a = 0; a < 3; ++a)
            drift.coefficients[size_t(a)][key == "c1" ? 0 : 1] = (*v)[a];
    } else {
        return fail(-EBADMSG, fmt::format("unknown key '{}' in [{}]", key, section));
    }
    return {};
}

Result<void> checkThermal(const ThermalDrift& d, const ThermalSectionSpec& spec) {
    auto inRange = [](double c) { return c >= kDieTemperatureMinC && c <= kDieTemperatureMaxC; };
    if (!inRange(d.referenceC) || !inRange(d.minC) || !inRange(d.maxC) || !(d.minC < d.maxC))
        return fail(-EINVAL,
                    fmt::format("[{}] reference {} and range {}..{} degC must lie "
                                "within {}..{} degC, the range increasing",
                                spec.name, formatDouble(d.referenceC), formatDouble(d.minC),
                                formatDouble(d.maxC), formatDouble(kDieTemperatureMinC),
                                formatDouble(kDieTemperatureMaxC)));
    for (const auto& axis : d.coefficients)
        if (!std::isfinite(axis[0]) || !std::isfinite(axis[1]) ||
            std::abs(axis[0]) > spec.maxPerC || std::abs(axis[1]) > spec.maxPerC2)
            return fail(-EINVAL, fmt::format("[{}] a drift coefficient is not finite or is beyond "
                                             "ten times the datasheet's worst drift",
                                             spec.name));
    return {};
}

// The model's bounds and the datasheet envelope, the fit's own (issue 26).
Result<void> checkThermalSection(const CalibrationRecord& record, const ThermalSectionSpec& spec) {
    const std::optional<ThermalDrift>& model = record.*spec.model;
    if (!model)
        return {};
    if (auto ok = checkThermal(*model, spec); !ok)
        return ok;
    if (auto beyond = checkThermalEnvelope(*model, thermalEnvelopeFor(record.device, spec.sensor)))
        return fail(-EINVAL, fmt::format("[{}] the model is refused: {}", spec.name, *beyond));
    return {};
}

void appendThermalSection(std::string& out, const char* name, const ThermalDrift& d) {
    out += fmt::format("\n[{}]\nreference = ", name);
    appendDouble(out, d.referenceC);
    out += "\nrange = ";
    appendDouble(out, d.minC);
    out += ' ';
    appendDouble(out, d.maxC);
    for (size_t term = 0; term < 2; ++term) {
        out += term == 0 ? "\nc1 = " : "\nc2 = ";
        appendVector(
            out, Vec3(d.coefficients[0][term], d.coefficients[1][term], d.coefficients[2][term]));
    }
    out += '\n';
}

Result<void> checkFinite(const CalibrationRecord& record) {
    if (!record.model.S.allFinite())
        return fail(-EINVAL, "S has a non-finite entry");
    if (!record.model.O.allFinite())
        return fail(-EINVAL, "O has a non-finite entry");
    for (const auto& [name, value] : record.metrics)
        if (!std::isfinite(value))
            return fail(-EINVAL, fmt::format("metric '{}' is not finite", name));
    return {};
}

Result<void> checkMatrix(const Mat3& S) {
    // The fit builds S from six parameters, so it is symmetric to the bit;
    // a tolerance only admits hand-edited files rounded in print.
    const double tolerance = 1e-9 * std::max(1.0, S.cwiseAbs().maxCoeff());
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (std::abs(S(i, j) - S(j, i)) > tolerance)
                return fail(-EINVAL,
                            fmt::format("S is not symmetric: S[{}][{}] = {} but "
                                        "S[{}][{}] = {}",
                                        i, j, formatDouble(S(i, j)), j, i, formatDouble(S(j, i))));
    Eigen::SelfAdjointEigenSolver<Mat3> solver(S, Eigen::EigenvaluesOnly);
    const double smallest = solver.eigenvalues().minCoeff();
    if (solver.info() != Eigen::Success || !(smallest > 0))
        return fail(-EINVAL, fmt::format("S is not positive definite (smallest eigenvalue {})",
                                         formatDouble(smallest)));
    return {};
}

} // namespace

Result<void> validateCalibration(const CalibrationRecord& record,
                                 std::optional<double> deviceScale) {
    if (auto ok = checkFinite(record); !ok)
        return ok;
    if (auto ok = checkMatrix(record.model.S); !ok)
        return ok;
    if (!std::isfinite(record.scale) || !(record.scale > 0))
        return fail(-EINVAL, fmt::format("scale {} is not a positive number of m/s^2 per count",
                                         formatDouble(record.scale)));
    if (!std::isfinite(record.gravity) || !(record.gravity > 0))
        return fail(-EINVAL, fmt::format("gravity {} is not a positive number of m/s^2",
                                         formatDouble(record.gravity)));
    if (record.temperatureC && !(*record.temperatureC >= kDieTemperatureMinC &&
                                 *record.temperatureC <= kDieTemperatureMaxC))
        return fail(-EINVAL, fmt::format("temperature {} degC is outside {}..{} degC",
                                         formatDouble(*record.temperatureC),
                                         formatDouble(kDieTemperatureMinC),
                                         formatDouble(kDieTemperatureMaxC)));
    // in_accel_scale is printed by the kernel with 6 or 9 decimals, so the
    // same setting always reads the same; relative 1e-6 absorbs only print
    // rounding, never the factor of 2 between full-scale ranges.
    if (deviceScale && std::abs(record.scale - *deviceScale) > 1e-6 * std::abs(*deviceScale))
        return fail(-EINVAL, fmt::format("calibration was made at scale {} but the device now "
                                         "reports {}: recalibrate at this full-scale range",
                                         formatDouble(record.scale), formatDouble(*deviceScale)));
    // Years 0-9999 only: what ISO 8601 in four digits can say and read back.
    if (parseTimestampUs(formatTimestampUs(record.createdAtUs)) != record.createdAtUs)
        return fail(-EINVAL,
                    fmt::format("creation time {} us is out of range", record.createdAtUs));
    for (const std::string* text : {&record.device, &record.method, &record.id})
        if (!storable(*text))
            return fail(-EINVAL, fmt::format("'{}' contains characters a calibration file cannot "
                                             "hold (control characters, ';', '#', edge blanks)",
                                             *text));
    for (const auto& [name, value] : record.metrics)
        if (!storableKey(name))
            return fail(-EINVAL, fmt::format("metric name '{}' is not [A-Za-z0-9_.-]+", name));
    if (record.hardwareOffsets)
        if (auto ok = validateHardwareOffsets(*record.hardwareOffsets); !ok)
            return ok;
    if (record.gyro)
        if (auto ok = validateGyroCalibration(*record.gyro); !ok)
            return ok;
    for (const ThermalSectionSpec& spec : kThermalSections)
        if (auto ok = checkThermalSection(record, spec); !ok)
            return ok;
    return {};
}

std::string formatCalibration(const CalibrationRecord& record) {
    std::string out;
    out += "# accelcal calibration, written by accelcald (docs/configuration.md).\n"
           "# A = S (V - O): V = raw counts x scale (m/s^2), O in m/s^2, S dimensionless.\n"
           "# The corrected frame is the sensor's own, up to a small rotation.\n"
           "[calibration]\n";
    // The oldest format that holds the record: older readers keep reading
    // what they can, and refuse what they would misapply.
    out += fmt::format("format = {}\n", !record.gyro        ? kCalibrationFormat
                                        : record.gyro->axes ? kCalibrationFormatV3
                                                            : kCalibrationFormatV2);
    out += fmt::format("id = {}\n", record.id);
    out += fmt::format("device = {}\n", record.device);
    out += fmt::format("created = {}\n", formatTimestampUs(record.createdAtUs));
    out += fmt::format("method = {}\n", record.method);
    out += "scale = ";
    appendDouble(out, record.scale);
    out += "\ngravity = ";
    appendDouble(out, record.gravity);
    out += '\n';
    if (record.temperatureC) {
        out += "temperature = ";
        appendDouble(out, *record.temperatureC);
        out += '\n';
    }
    for (size_t row = 0; row < kRowKeys.size(); ++row) {
        out += kRowKeys[row];
        out += " = ";
        appendVector(out, record.model.S.row(Eigen::Index(row)));
        out += '\n';
    }
    out += "O = ";
    appendVector(out, record.model.O);
    out += '\n';
    if (!record.metrics.empty()) {
        out += "\n[metrics]\n";
        for (const auto& [name, value] : record.metrics) {
            out += name;
            out += " = ";
            appendDouble(out, value);
            out += '\n';
        }
    }
    if (record.hardwareOffsets)
        appendHardwareOffsets(out, *record.hardwareOffsets);
    if (record.thermal)
        appendThermalSection(out, "thermal", *record.thermal);
    if (record.gyro) {
        out += "\n[gyro]\nbias = ";
        appendVector(out, record.gyro->bias);
        out += "\nbias_stderr = ";
        appendVector(out, record.gyro->biasStderr);
        out += fmt::format("\nposes = {}\n", record.gyro->poses);
        if (const std::optional<GyroAxes>& axes = record.gyro->axes) {
            out += "scale = ";
            appendVector(out, axes->scale);
            for (size_t row = 0; row < kGyroMisalignmentKeys.size(); ++row) {
                out += fmt::format("\n{} = ", kGyroMisalignmentKeys[row]);
                appendVector(out, axes->misalignment.row(Eigen::Index(row)));
            }
            out += '\n';
        }
    }
    if (record.gyroThermal)
        appendThermalSection(out, kGyroThermalSection, *record.gyroThermal);
    return out;
}

Result<CalibrationRecord> parseCalibration(std::string_view text) {
    auto entries = parseIni(text);
    if (!entries)
        return fail(entries.error().code, entries.error().message);

    CalibrationRecord record;
    std::set<std::pair<std::string, std::string>> seen;
    bool haveFormat = false;
    int version = 0;
    for (const IniEntry& entry : *entries) {
        auto where = fmt::format("line {}", entry.line);
        if (!seen.emplace(entry.section, entry.key).second)
            return fail(-EBADMSG,
                        fmt::format("{}: [{}] {} given twice", where, entry.section, entry.key));
        if (entry.section == "calibration") {
            if (entry.key == "format") {
                auto ok = checkFormat(entry.value);
                if (!ok)
                    return fail(ok.error(), where);
                version = *ok;
                haveFormat = true;
                continue;
            }
            if (!haveFormat)
                return fail(-EBADMSG, fmt::format("{}: 'format = {}' must come first", where,
                                                  kCalibrationFormat));
            if (auto ok = assignField(record, entry); !ok)
                return fail(ok.error(), where);
        } else if (entry.section == "metrics") {
            if (!storableKey(entry.key))
                return fail(-EBADMSG, fmt::format("{}: metric name '{}' is not [A-Za-z0-9_.-]+",
                                                  where, entry.key));
            auto value = parseFinite(entry.value);
            if (!value)
                return fail(value.error(), fmt::format("{}: {}", where, entry.key));
            record.metrics[entry.key] = *value;
        } else if (entry.section == kHardwareOffsetsSection) {
            if (!record.hardwareOffsets)
                record.hardwareOffsets.emplace();
            if (auto ok =
                    assignHardwareOffsetsField(*record.hardwareOffsets, entry.key, entry.value);
                !ok)
                return fail(ok.error(), where);
        } else if (const ThermalSectionSpec* spec = findThermalSection(entry.section)) {
            std::optional<ThermalDrift>& model = record.*spec->model;
            if (!model)
                model.emplace();
            if (auto ok = assignThermal(*model, entry, spec->name); !ok)
                return fail(ok.error(), where);
        } else if (entry.section == kGyroSection && version >= 2) {
            if (!record.gyro)
                record.gyro.emplace();
            if (auto ok = assignGyroField(*record.gyro, entry, version); !ok)
                return fail(ok.error(), where);
        } else if (entry.section.empty()) {
            return fail(-EBADMSG, fmt::format("{}: '{}' outside a section", where, entry.key));
        } else {
            return fail(-EBADMSG, fmt::format("{}: unknown section [{}]", where, entry.section));
        }
    }
    if (!haveFormat)
        return fail(-EBADMSG, fmt::format("not an accelcal calibration file (no [calibration] "
                                          "format = {})",
                                          kCalibrationFormat));
    for (const char* required : {"S.row0", "S.row1", "S.row2", "O", "scale", "gravity"})
        if (!seen.contains({"calibration", required}))
            return fail(-EBADMSG, fmt::format("[calibration] {} is missing", required));
    if (record.hardwareOffsets)
        for (const char* required : {"factory", "written"})
            if (!seen.contains({kHardwareOffsetsSection, required}))
                return fail(-EBADMSG,
                            fmt::format("[{}] {} is missing", kHardwareOffsetsSection, required));
    if (record.gyro)
        for (const char* required : {"bias", "bias_stderr", "poses"})
            if (!seen.contains({kGyroSection, required}))
                return fail(-EBADMSG, fmt::format("[gyro] {} is missing", required));
    if (record.gyro && record.gyro->axes) {
        if (!seen.contains({kGyroSection, "scale"}))
            return fail(-EBADMSG, "[gyro] scale is missing");
        for (const char* required : kGyroMisalignmentKeys)
            if (!seen.contains({kGyroSection, required}))
                return fail(-EBADMSG, fmt::format("[gyro] {} is missing", required));
    }
    for (const ThermalSectionSpec& spec : kThermalSections) {
        std::optional<ThermalDrift>& model = record.*spec.model;
        if (!model)
            continue;
        for (const char* required : {"reference", "range", "c1", "c2"})
            if (!seen.contains({spec.name, required}))
                return fail(-EBADMSG, fmt::format("[{}] {} is missing", spec.name, required));
        for (size_t a = 0; a < 3; ++a)
            model->degree[a] = model->coefficients[a][1] != 0 ? 2 : 1;
        // The fit's bound, applied to what is loaded (issue 26): a model
        // beyond the datasheet is not applied; the calibration stands.
        if (checkThermal(*model, spec))
            if (auto beyond =
                    checkThermalEnvelope(*model, thermalEnvelopeFor(record.device, spec.sensor))) {
                record.*spec.refused = *beyond;
                model.reset();
            }
    }

    if (auto ok = validateCalibration(record, std::nullopt); !ok)
        return fail(ok.error().code, ok.error().message);
    /*
     * The fit's own plausibility limits (fit/plausibility.h): an S of 1e6 I
     * or an offset of 3 g is as wrong read from a file (hand-edited, from
     * another sensor, corrupted in a way that still parses) as out of a fit.
     * Warnings (slightly outside the datasheet) are not a reason to refuse
     * a calibration that the fit accepted.
     */
    const Plausibility plausibility = checkPlausible(record.model);
    if (!plausibility.ok()) {
        std::string reason = "implausible calibration: ";
        for (size_t i = 0; i < plausibility.rejections.size(); ++i)
            reason += (i ? "; " : "") + plausibility.rejections[i];
        return fail(-EINVAL, reason);
    }
    if (auto ok = Gravity::checkValue(record.gravity); !ok)
        return fail(-EINVAL, "gravity: " + ok.error().message);
    return record;
}

Result<CalibrationRecord> loadCalibration(const std::string& path) {
    auto text = readFileLimited(path, kMaxFileSize);
    if (!text)
        return fail(text.error().code, text.error().message);
    auto record = parseCalibration(*text);
    if (!record)
        return fail(record.error(), path);
    return record;
}

Result<void> saveCalibration(const std::string& path, const CalibrationRecord& record) {
    if (auto ok = validateCalibration(record, std::nullopt); !ok)
        return fail(ok.error(), fmt::format("Failed to save calibration to {}", path));
    return writeFileAtomic(path, formatCalibration(record), 0644);
}

std::string newCalibrationId() {
    std::random_device device;
    std::string id;
    for (int i = 0; i < 4; ++i)
        id += fmt::format("{:08x}", device());
    return id;
}

int64_t currentTimeUs() {
    struct timespec ts {};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    return int64_t(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::string formatTimestampUs(int64_t usSinceEpoch) {
    // Floor division so that times before 1970 still print a valid date.
    int64_t seconds = usSinceEpoch / 1'000'000;
    int64_t micros = usSinceEpoch % 1'000'000;
    if (micros < 0) {
        micros += 1'000'000;
        seconds -= 1;
    }
    time_t t = time_t(seconds);
    struct tm tm {};
    ::gmtime_r(&t, &tm);
    return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:06}Z", tm.tm_year + 1900,
                       tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros);
}

std::optional<int64_t> parseTimestampUs(std::string_view text) {
    // YYYY-MM-DDTHH:MM:SS[.ffffff]Z, UTC only: the file is read on boards
    // whose time zone is anyone's guess.
    auto digits = [&](size_t pos, size_t count) -> std::optional<int> {
        if (pos + count > text.size())
            return std::nullopt;
        int value = 0;
        for (size_t i = pos; i < pos + count; ++i) {
            if (text[i] < '0' || text[i] > '9')
                return std::nullopt;
            value = value * 10 + (text[i] - '0');
        }
        return value;
    };
    if (text.size() < 20 || text[4] != '-' || text[7] != '-' || (text[10] != 'T') ||
        text[13] != ':' || text[16] != ':' || text.back() != 'Z')
        return std::nullopt;
    auto year = digits(0, 4), month = digits(5, 2), day = digits(8, 2);
    auto hour = digits(11, 2), minute = digits(14, 2), second = digits(17, 2);
    if (!year || !month || !day || !hour || !minute || !second)
        return std::nullopt;
    int64_t micros = 0;
    std::string_view fraction = text.substr(19, text.size() - 20);
    if (!fraction.empty()) {
        if (fraction.front() != '.' || fraction.size() < 2 || fraction.size() > 7)
            return std::nullopt;
        auto f = digits(20, fraction.size() - 1);
        if (!f)
            return std::nullopt;
        micros = *f;
        for (size_t i = fraction.size() - 1; i < 6; ++i)
            micros *= 10;
    }
    if (*month < 1 || *month > 12 || *day < 1 || *day > 31 || *hour > 23 || *minute > 59 ||
        *second > 59)
        return std::nullopt;
    struct tm tm {};
    tm.tm_year = *year - 1900;
    tm.tm_mon = *month - 1;
    tm.tm_mday = *day;
    tm.tm_hour = *hour;
    tm.tm_min = *minute;
    tm.tm_sec = *second;
    time_t t = ::timegm(&tm);
    // timegm normalises 31 February into March; such a date is not valid.
    if (tm.tm_mday != *day || tm.tm_mon != *month - 1)
        return std::nullopt;
    return int64_t(t) * 1'000'000 + micros;
}

} // namespace accel
