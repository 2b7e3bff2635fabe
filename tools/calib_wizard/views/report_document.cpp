// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/report_document.h"

#include <fmt/format.h>

#include "views/output.h"
#include "views/report_plots.h"
#include "views/report_svg.h"

namespace accel::cli {

namespace {

constexpr double kPageWidth = 1000, kPageHeight = 1200;

// Print-friendly: black text, thin grey grid, one font family.
constexpr const char* kStyle = R"(
text { font-family: "DejaVu Sans", Verdana, sans-serif; font-size: 12px; fill: #000; }
.title { font-size: 20px; font-weight: bold; }
.subtitle { font-size: 12px; }
.plot-title { font-size: 14px; font-weight: bold; }
.axis-title { font-size: 12px; }
.tick, .note, .history { font-size: 11px; }
.history { font-family: "DejaVu Sans Mono", monospace; }
.series-label { font-size: 11px; font-weight: bold; }
.marker-label { font-size: 9px; fill: #fff; font-weight: bold; }
.frame { fill: none; stroke: #000; stroke-width: 1; }
.grid { stroke: #cccccc; stroke-width: 1; }
.zero { stroke: #000; stroke-width: 1.5; }
.axis { stroke: #000; }
.disc { fill: #f4f4f4; stroke: #000; }
)";

std::string body(const ReportData& d) {
    std::string out;
    out += "<defs><pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
           "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#F7D9C4\"/>"
           "<line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#D55E00\" stroke-width=\"3\"/>"
           "</pattern></defs>\n";
    out += svg::rect(0, 0, kPageWidth, kPageHeight, "fill=\"#ffffff\"");
    out += svg::text(30, 34, "accelcal calibration report", "class=\"title\"");
    std::string subtitle = "calibration";
    if (!d.id.empty())
        subtitle += " " + d.id;
    if (!d.method.empty())
        subtitle += " by " + d.method;
    if (d.createdAtUs > 0)
        subtitle += ", made " + formatTimestampUs(d.createdAtUs);
    if (!d.device.empty())
        subtitle += ", " + d.device;
    subtitle += fmt::format("; g = {:.5f} m/s^2; from {}", d.gravity, d.source);
    out += svg::text(30, 56, subtitle, "class=\"subtitle\"");
    out += poseErrorPlot(d, {80, 110, 380, 230}, false);
    out += poseErrorPlot(d, {580, 110, 380, 230}, true);
    out += orientationPlot(d, {30, 440, 480, 300});
    out += thermalPlot(d, {600, 440, 360, 230});
    out += driftPlot(d, {80, 810, 380, 110});
    out += historyList(d, {580, 820, 400, 160});
    out += gyroPlot(d, {80, 1010, 380, 110});
    return out;
}

std::string svgElement(const ReportData& d, bool standalone) {
    return fmt::format("<svg style=\"display:block\" {}width=\"{}\" height=\"{}\" viewBox=\"0 0 {} "
                       "{}\" role=\"img\">\n"
                       "<title>accelcal calibration report</title>\n<style>{}</style>\n{}</svg>\n",
                       standalone ? "xmlns=\"http://www.w3.org/2000/svg\" " : "", kPageWidth,
                       kPageHeight, kPageWidth, kPageHeight, kStyle, body(d));
}

} // namespace

std::string reportSvg(const ReportData& data) {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + svgElement(data, true);
}

std::string reportHtml(const ReportData& data) {
    return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
           "<title>accelcal calibration report</title></head>\n<body style=\"margin:0; "
           "overflow:hidden\">\n" +
           svgElement(data, false) + "</body></html>\n";
}

} // namespace accel::cli
