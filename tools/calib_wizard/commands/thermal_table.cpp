// SPDX-License-Identifier: LGPL-2.1-or-later
#include "commands/thermal_table.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include <fmt/format.h>

#include "base/file_read.h"
#include "base/number_format.h"
#include "base/text_escape.h"
#include "capture/calibrate.h"
#include "capture/text_rows.h"
#include "commands/thermal_recording.h"
#include "fit/gravity.h"

namespace accel::cli {

namespace {

// Rows given to the unit detection: a strided subset, in this many poses.
constexpr size_t kUnitPoses = 32;
constexpr size_t kUnitRowsPerPose = 256;

std::string lower(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// Column of each of x, y, z, temperature; -1 where the header has none.
std::array<int, 4> headerColumns(const std::vector<std::string_view>& fields) {
    std::array<int, 4> columns{-1, -1, -1, -1};
    const std::vector<std::vector<std::string_view>> names = {
        {"ax", "accel_x", "x"},
        {"ay", "accel_y", "y"},
        {"az", "accel_z", "z"},
        {"temp_c", "temperature", "temperature_c", "temp", "die_temp"}};
    for (size_t i = 0; i < fields.size(); ++i) {
        const std::string name = lower(fields[i]);
        for (size_t c = 0; c < names.size(); ++c)
            if (std::find(names[c].begin(), names[c].end(), name) != names[c].end())
                columns[c] = static_cast<int>(i);
    }
    return columns;
}

struct Row {
    std::array<double, 3> v;
    double temperatureC;
};

void dropped(ThermalInput& input, size_t& counter, std::string why) {
    if (input.malformed + input.outOfRange == 0)
        input.firstDropped = std::move(why);
    ++counter;
}

Outcome<ThermalInput> fromRecording(std::string_view text, const std::string& name) {
    auto recording = parseThermalRecording(text, name);
    if (!recording)
        return std::unexpected(recording.error());
    ThermalInput input;
    input.format = std::string(recording->header.version >= 2 ? kThermalRecordingFormatV2
                                                              : kThermalRecordingFormat);
    input.device = recording->header.device;
    input.rows = recording->intervals.size();
    for (const ThermalInterval& i : recording->intervals) {
        input.samples.push_back({i.temperatureC, i.v});
        if (i.gyro)
            input.gyroSamples.push_back({i.temperatureC, *i.gyro});
    }
    if (recording->partialLineDropped)
        input.notes.push_back("the last line was incomplete (a write cut short): dropped");
    return input;
}

} // namespace

Outcome<ThermalInput> parseThermalTable(std::string_view text, const std::string& name,
                                        const ThermalInputOptions& options) {
    const size_t first = text.find_first_not_of(" \t\r\n");
    if (first != std::string_view::npos && text[first] == '{')
        return fromRecording(text, name);

    ThermalInput input;
    input.format = "table";
    std::vector<Row> rows;
    std::optional<std::array<int, 4>> columns;
    size_t expected = 0;
    TableRows lines(text);
    std::string_view line;
    while (lines.next(line)) {
        const size_t number = lines.number();
        if (!columns) {
            const auto fields = splitRow(line);
            columns = headerColumns(fields);
            expected = fields.size();
            if (std::any_of(columns->begin(), columns->end(), [](int c) { return c < 0; }))
                return failure(ExitCode::BadInput,
                               fmt::format("{}: line {}: the header must name the acceleration "
                                           "columns (ax, ay, az) and the temperature column "
                                           "(temp_c), found \"{}\"",
                                           name, number, escapeControl(line.substr(0, 80))));
            continue;
        }
        const auto fields = splitRow(line);
        if (fields.size() != expected) {
            dropped(input, input.malformed,
                    fmt::format("line {}: expected {} fields, found {}", number, expected,
                                fields.size()));
            continue;
        }
        Row row{};
        bool ok = true;
        for (size_t c = 0; c < 4 && ok; ++c) {
            const auto value = parseDouble(fields[size_t((*columns)[c])]);
            ok = value && std::isfinite(*value);
            if (ok)
                (c < 3 ? row.v[c] : row.temperatureC) = *value;
        }
        if (!ok) {
            dropped(input, input.malformed, fmt::format("line {}: not a number", number));
            continue;
        }
        if (row.temperatureC < kDieTemperatureMinC || row.temperatureC > kDieTemperatureMaxC) {
            dropped(input, input.outOfRange,
                    fmt::format("line {}: {} degC is no die temperature", number,
                                formatDouble(row.temperatureC)));
            continue;
        }
        rows.push_back(row);
    }
    if (!columns)
        return failure(ExitCode::BadInput, name + ": empty: no header, no rows");
    input.rows = rows.size() + input.malformed + input.outOfRange;

    // The unit as `fit` chooses it, from a strided subset of the rows.
    Capture sample;
    sample.unitsStated = false;
    sample.scale = options.scale.value_or(kMpu6050Scale2g);
    const size_t poses = std::min(kUnitPoses, rows.size());
    for (size_t p = 0; p < poses; ++p) {
        RawPose pose;
        const size_t begin = rows.size() * p / poses, end = rows.size() * (p + 1) / poses;
        const size_t step = std::max<size_t>(1, (end - begin) / kUnitRowsPerPose);
        for (size_t i = begin; i < end; i += step)
            pose.counts.push_back(rows[i].v);
        sample.poses.push_back(std::move(pose));
    }
    CalibrateOptions unitOptions;
    unitOptions.units = options.units;
    unitOptions.scale = options.scale;
    unitOptions.countOffset = options.countOffset;
    const auto values = resolveUnits(sample, unitOptions, kStandardGravity, input.notes);
    if (!values)
        return failure(ExitCode::BadInput, name + ": " + values.error());
    input.units = values->units;
    input.scale = values->scale;

    const SampleUnits range{values->units, values->countOffset, values->scale, false};
    for (const Row& row : rows) {
        if (!sampleInRange(row.v, range)) {
            dropped(input, input.outOfRange, "a reading beyond the sensor's range");
            continue;
        }
        const Vec3 v(row.v[0] - values->countOffset, row.v[1] - values->countOffset,
                     row.v[2] - values->countOffset);
        input.samples.push_back({row.temperatureC, v * values->scale});
    }
    if (input.malformed + input.outOfRange > 0)
        input.notes.push_back(fmt::format("dropped {} rows: {} short or not numbers, {} out of "
                                          "the sensor's or the die's range (the first: {})",
                                          input.malformed + input.outOfRange, input.malformed,
                                          input.outOfRange, input.firstDropped));
    if (input.samples.empty())
        return failure(ExitCode::BadInput, name + ": no valid rows");
    return input;
}

Outcome<ThermalInput> loadThermalInput(const std::string& path,
                                       const ThermalInputOptions& options) {
    auto text = readFileLimited(path, kMaxCaptureFileBytes);
    if (!text)
        return failure(ExitCode::BadInput, fmt::format("{}: {}", path, text.error().message));
    return parseThermalTable(*text, path, options);
}

} // namespace accel::cli
