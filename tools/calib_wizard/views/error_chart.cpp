// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/error_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "base/text_escape.h"
#include "base/units.h"
#include "fit/gravity.h"
#include "views/output.h"
#include "views/terminal.h"

namespace accel::cli {

namespace {

constexpr size_t kLabelColumns = 14;
constexpr size_t kValueColumns = 14; // " -123.456 mg"
constexpr const char* kEighths[] = {"", "▏", "▎", "▍", "▌", "▋", "▊", "▉"};

std::string fitLabel(const std::string& label) {
    std::string text = escapeControl(label);
    // Labels from files are ASCII in practice; anything else is cut by bytes
    // and padded as if one column each, which stays within the width.
    for (char& c : text)
        if (static_cast<unsigned char>(c) >= 0x80)
            c = '?';
    if (text.size() > kLabelColumns)
        text = text.substr(0, kLabelColumns - 1) + "~";
    return text + std::string(kLabelColumns - text.size(), ' ');
}

std::string bar(double fraction, size_t columns, bool unicode) {
    const double cells = std::clamp(fraction, 0.0, 1.0) * double(columns);
    size_t whole = size_t(cells);
    if (!unicode)
        return std::string(std::min(columns, size_t(std::lround(cells))), '#');
    std::string out;
    for (size_t i = 0; i < whole; ++i)
        out += "█";
    const size_t eighth = size_t((cells - double(whole)) * 8);
    if (whole < columns && eighth > 0)
        out += kEighths[eighth];
    return out;
}

} // namespace

std::vector<std::string> errorChartLines(std::string_view title, const std::vector<ChartBar>& bars,
                                         bool unicode, size_t width) {
    std::vector<std::string> lines;
    if (bars.empty())
        return lines;
    double largest = 0;
    for (const ChartBar& b : bars)
        if (std::isfinite(b.mg))
            largest = std::max(largest, std::abs(b.mg));
    const size_t columns =
        width > kLabelColumns + kValueColumns + 2 ? width - kLabelColumns - kValueColumns - 2 : 10;
    lines.push_back(fmt::format("{} (bar: |error|, full = {:.3f} mg)", title, largest));
    for (const ChartBar& b : bars) {
        const double fraction = largest > 0 && std::isfinite(b.mg) ? std::abs(b.mg) / largest : 0;
        std::string drawn = bar(fraction, columns, unicode);
        const size_t drawnColumns = unicode ? (drawn.size() + 2) / 3 : drawn.size();
        drawn += std::string(columns - std::min(columns, drawnColumns), ' ');
        lines.push_back(fmt::format("{} {} {:>+9.3f} mg", fitLabel(b.label), drawn, b.mg));
    }
    return lines;
}

bool localeIsUtf8() {
    for (const char* name : {"LC_ALL", "LC_CTYPE", "LANG"}) {
        const char* value = std::getenv(name);
        if (value && *value) {
            std::string v(value);
            std::transform(v.begin(), v.end(), v.begin(),
                           [](unsigned char c) { return char(std::tolower(c)); });
            return v.find("utf-8") != std::string::npos || v.find("utf8") != std::string::npos;
        }
    }
    return false;
}

void printErrorChart(bool json, std::string_view title, const std::vector<ChartBar>& bars) {
    if (json || !stdoutIsTerminal())
        return;
    printLines(errorChartLines(title, bars, localeIsUtf8()));
}

std::vector<ChartBar> chartBars(const std::vector<ScoredOrientation>& scored) {
    std::vector<ChartBar> bars;
    for (const ScoredOrientation& s : scored)
        bars.push_back({fmt::format("{} {}", s.index, s.label), s.error / kMilliG});
    return bars;
}

std::vector<ChartBar> chartBars(const nlohmann::json& fitReport) {
    std::vector<ChartBar> bars;
    const auto poses = fitReport.find("poses");
    if (poses == fitReport.end() || !poses->is_array())
        return bars;
    for (const auto& p : *poses)
        if (p.is_object())
            bars.push_back(
                {fmt::format("{} {}", field<int>(p, "pose", 0), field<std::string>(p, "label", "")),
                 field<double>(p, "residual", 0) / kMilliG});
    return bars;
}

std::vector<ChartBar> chartBars(const ThermalFit& fit) {
    std::vector<ChartBar> bars;
    for (int a = 0; a < 3; ++a) {
        bars.push_back(
            {fmt::format("{} uncompensated", kAxisName[a]), fit.heldOutUncompensated[a] / kMilliG});
        bars.push_back(
            {fmt::format("{} compensated", kAxisName[a]), fit.heldOutCompensated[a] / kMilliG});
    }
    return bars;
}

} // namespace accel::cli
