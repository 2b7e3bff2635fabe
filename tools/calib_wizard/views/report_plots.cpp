// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/report_plots.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "fit/gravity.h"
#include "views/output.h"
#include "views/report_svg.h"

namespace accel::cli {

namespace {

using namespace svg;

std::string attrs(std::string_view cls, std::string_view fill, std::string_view extra = {}) {
    return fmt::format("class=\"{}\" fill=\"{}\" {}", cls, fill, extra);
}

// A panel that has nothing to draw says why, in its frame.
std::string emptyPanel(const Box& b, std::string_view title, std::string_view why) {
    std::string out =
        text(b.x + b.w / 2, b.y - 14, title, "class=\"plot-title\" text-anchor=\"middle\"");
    out += rect(b.x, b.y, b.w, b.h, "class=\"frame\"");
    out += text(b.x + b.w / 2, b.y + b.h / 2, why, "class=\"note\" text-anchor=\"middle\"");
    return out;
}

// A dashed reference line at +-value across the frame, labelled at its end.
std::string referenceLines(const Frame& f, double value, std::string_view label,
                           std::string_view colour, std::string_view dash, std::string_view cls) {
    std::string out;
    for (double v : {value, -value}) {
        const double y = f.sy(v);
        if (y < f.y || y > f.y + f.h)
            continue;
        out += line(f.x, y, f.x + f.w, y,
                    fmt::format("class=\"{}\" stroke=\"{}\" stroke-dasharray=\"{}\" "
                                "stroke-width=\"2\"",
                                cls, colour, dash));
    }
    out += text(f.x + f.w - 4, f.sy(value) - 4, label,
                fmt::format("class=\"series-label\" fill=\"{}\" text-anchor=\"end\"", colour));
    return out;
}

} // namespace

std::string poseErrorPlot(const ReportData& data, const Box& b, bool after) {
    const std::string title =
        after ? "After calibration: |a| - g per pose" : "Before calibration: |a| - g per pose";
    if (data.poses.empty())
        return emptyPanel(b, title, "No poses: give --capture FILE, or a fit --json report");
    double extent = 0;
    for (const ReportPose& p : data.poses)
        extent = std::max(extent, std::abs(after ? p.afterMg : p.beforeMg));
    if (after)
        for (const auto& figure : {data.leaveOneOutMg, data.heldOutMg})
            if (figure)
                extent = std::max(extent, *figure);
    extent = std::max(extent * 1.15, after ? 0.05 : 1.0);

    Frame f{b.x, b.y, b.w, b.h, {}, {}, title, "pose", "|a| - g (mg)"};
    f.sx = Scale{0, double(data.poses.size()), b.x, b.x + b.w};
    f.sy = Scale{-extent, extent, b.y + b.h, b.y};
    std::string out = axes(f, {}, ticks(-extent, extent, 6));
    const double slot = b.w / double(data.poses.size());
    for (size_t i = 0; i < data.poses.size(); ++i) {
        const ReportPose& p = data.poses[i];
        const double v = after ? p.afterMg : p.beforeMg;
        const double x = f.sx(double(i)) + slot * 0.2;
        out += fmt::format("<g id=\"pose-{}-{}\">\n", i + 1, after ? "after" : "before");
        out += fmt::format("<title>{}: {:.3f} mg</title>\n", xmlText(p.label), v);
        out += rect(x, f.sy(0), slot * 0.6, f.sy(v) - f.sy(0),
                    after ? attrs("bar bar-after", kBlue)
                          : attrs("bar bar-before", "url(#hatch)",
                                  fmt::format("stroke=\"{}\"", kVermillion)));
        out += "</g>\n";
        if (data.poses.size() <= 24)
            out += text(x + slot * 0.3, b.y + b.h + 18, std::to_string(i + 1),
                        "class=\"tick\" text-anchor=\"middle\"");
    }
    if (after) {
        if (data.leaveOneOutMg)
            out += referenceLines(f, *data.leaveOneOutMg,
                                  fmt::format("leave-one-out RMS {:.3f} mg", *data.leaveOneOutMg),
                                  kVermillion, "8 4", "ref-loo");
        if (data.heldOutMg)
            out += referenceLines(f, *data.heldOutMg,
                                  fmt::format("check RMS {:.3f} mg", *data.heldOutMg), kGreen,
                                  "2 3", "ref-held-out");
        if (!data.leaveOneOutMg && !data.heldOutMg)
            out += text(b.x + b.w - 4, b.y + 14,
                        "no leave-one-out (9 poses) or held-out figure: calib-wizard check",
                        "class=\"note\" text-anchor=\"end\"");
    }
    return out;
}

std::string orientationPlot(const ReportData& data, const Box& b) {
    const std::string title = "Orientations: used (circles) and checked (triangles)";
    std::string out =
        text(b.x + b.w / 2, b.y - 14, title, "class=\"plot-title\" text-anchor=\"middle\"");
    const double r = std::min(b.w / 4 - 12, b.h / 2 - 30);
    const double cy = b.y + r + 8;
    for (int half = 0; half < 2; ++half) {
        const double cx = b.x + b.w / 4 + half * b.w / 2;
        const double sign = half == 0 ? 1 : -1; // z > 0 from above; z < 0 from below (x mirrored)
        out += circle(cx, cy, r, "class=\"disc\"");
        out += circle(cx, cy, r * std::cos(M_PI / 4), "class=\"grid\" fill=\"none\"");
        out += line(cx - r, cy, cx + r, cy, "class=\"grid\"");
        out += line(cx, cy - r, cx, cy + r, "class=\"grid\"");
        out += text(cx + r + 2, cy + 4, sign > 0 ? "+x" : "-x", "class=\"tick\"");
        out += text(cx - 14, cy - r + 4, "+y", "class=\"tick\" text-anchor=\"middle\"");
        out += text(cx, cy + r + 16,
                    half == 0 ? "z > 0: seen from above, face up" : "z < 0: seen from below",
                    "class=\"axis-title\" text-anchor=\"middle\"");
        // A point on this disc at `d`, or false when d is on the other.
        auto place = [&](const Vec3& d, double& x, double& y) {
            x = cx + sign * d.x() * r;
            y = cy - d.y() * r;
            return (d.z() >= 0) == (half == 0);
        };
        double x = 0, y = 0;
        for (size_t i = 0; i < data.poses.size(); ++i) {
            if (!place(data.poses[i].direction, x, y))
                continue;
            out += fmt::format("<g id=\"used-{}\"><title>{}</title>\n", i + 1,
                               xmlText(data.poses[i].label));
            out += circle(x, y, 7, attrs("point-used", kBlue, "stroke=\"#000\""));
            out += text(x, y + 3.5, std::to_string(i + 1),
                        "class=\"marker-label\" text-anchor=\"middle\"");
            out += "</g>\n";
        }
        for (size_t i = 0; i < data.checked.size(); ++i) {
            if (!place(data.checked[i].direction, x, y))
                continue;
            out += fmt::format("<g id=\"checked-{}\"><title>{}: {:.3f} mg</title>\n", i + 1,
                               xmlText(data.checked[i].label), data.checked[i].errorMg);
            out += triangle(x, y, 8, attrs("point-checked", kOrange, "stroke=\"#000\""));
            out += "</g>\n";
        }
    }
    out += text(b.x + 4, b.y + b.h - 4,
                fmt::format("{} used, {} checked; the sensor's frame, unit sphere",
                            data.poses.size(), data.checked.size()),
                "class=\"note\"");
    return out;
}

std::string thermalPlot(const ReportData& data, const Box& b) {
    const std::string title = "Thermal model: O(T) - O(T0) per axis";
    if (!data.thermal)
        return emptyPanel(b, title, "No thermal model (calib-wizard thermal; --thermal FILE)");
    const ThermalDrift& d = *data.thermal;
    const double margin = std::max(5.0, (d.maxC - d.minC) * 0.3);
    const double lo = d.minC - margin, hi = d.maxC + margin;
    auto change = [&](size_t axis, double t) {
        // accelcald holds the correction at the range's ends (fit/thermal.h).
        const double u = std::clamp(t, d.minC, d.maxC) - d.referenceC;
        return (d.coefficients[axis][0] * u + d.coefficients[axis][1] * u * u) / kMilliG;
    };
    double extent = 0.1;
    for (size_t a = 0; a < 3; ++a)
        for (double t : {lo, hi, d.minC, d.maxC})
            extent = std::max(extent, std::abs(change(a, t)) * 1.15);
    for (const auto& [t, v] : data.thermalPoints)
        extent = std::max(extent, std::abs(v) * 1.15);
    Frame f{b.x, b.y, b.w, b.h, {}, {}, title, "die temperature (degC)", "offset change (mg)"};
    f.sx = Scale{lo, hi, b.x, b.x + b.w};
    f.sy = Scale{-extent, extent, b.y + b.h, b.y};
    std::string out = rect(f.sx(d.minC), b.y, f.sx(d.maxC) - f.sx(d.minC), b.h,
                           "class=\"measured-range\" fill=\"#E8E8E8\"");
    out += axes(f, ticks(lo, hi, 6), ticks(-extent, extent, 6));
    out += text(f.sx((d.minC + d.maxC) / 2), b.y + 14, "measured",
                "class=\"note\" text-anchor=\"middle\"");
    out += text(f.sx(lo) + 4, b.y + 14, "held (not measured)", "class=\"note\"");
    const std::string_view colours[] = {kBlue, kVermillion, kGreen};
    const std::string_view dashes[] = {"none", "9 4", "6 2 1 2"};
    for (size_t a = 0; a < 3; ++a) {
        auto path = [&](double t0, double t1, std::string_view cls, std::string_view dash) {
            std::string points;
            for (int k = 0; k <= 40; ++k) {
                const double t = t0 + (t1 - t0) * k / 40;
                points += fmt::format("{},{} ", num(f.sx(t)), num(f.sy(change(a, t))));
            }
            return fmt::format("<polyline class=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
                               "stroke-width=\"2.5\" stroke-dasharray=\"{}\"/>\n",
                               cls, points, colours[a], dash);
        };
        out += path(d.minC, d.maxC, "thermal-measured", dashes[a]);
        out += path(lo, d.minC, "thermal-extrapolated", "1 5");
        out += path(d.maxC, hi, "thermal-extrapolated", "1 5");
        out += text(f.sx(d.maxC) + 4, f.sy(change(a, d.maxC)) - 4,
                    fmt::format("{} ({})", kAxisName[a], d.degree[a] == 2 ? "quadratic" : "linear"),
                    fmt::format("class=\"series-label\" fill=\"{}\"", colours[a]));
    }
    for (const auto& [t, v] : data.thermalPoints)
        out += circle(f.sx(t), f.sy(v), 3, attrs("thermal-point", kBlack));
    return out;
}

namespace {

// The estimate over time: a step line through its points up to the
// report's time, the bound across; points above it are triangles.
std::string driftTrailPlot(const ReportData& data, const Box& b) {
    const std::string title = "Drift watch over time: RMS of |a| - g against its bound";
    const auto& trail = data.driftTrail;
    const double bound = data.driftBoundMg > 0 ? data.driftBoundMg : 1;
    double top = bound;
    for (const auto& point : trail)
        top = std::max(top, point.second);
    top *= 1.3;
    // Time before the report: seconds, minutes or hours, by the trail's span.
    const double spanUs = double(data.driftNowUs - trail.front().first);
    const char* unit = spanUs > 3 * 3600e6 ? "hours" : spanUs > 180e6 ? "minutes" : "seconds";
    const double perUnit = spanUs > 3 * 3600e6 ? 3600e6 : spanUs > 180e6 ? 60e6 : 1e6;
    const double start = -std::max(spanUs / perUnit, 10e6 / perUnit);
    auto ago = [&](uint64_t atUs) { return -double(data.driftNowUs - atUs) / perUnit; };
    Frame f{b.x, b.y, b.w, b.h, {}, {}, title, "", "RMS (mg)"};
    f.xTitle = fmt::format("{} before the report", unit);
    f.sx = Scale{start * 1.05, 0, b.x, b.x + b.w};
    f.sy = Scale{0, top, b.y + b.h, b.y};
    std::string out = axes(f, ticks(start * 1.05, 0, 5), ticks(0, top, 4));
    std::string steps;
    for (size_t i = 0; i < trail.size(); ++i) {
        const double x = f.sx(ago(trail[i].first)), y = f.sy(trail[i].second);
        const double next = i + 1 < trail.size() ? f.sx(ago(trail[i + 1].first)) : f.sx(0);
        steps += fmt::format("{},{} {},{} ", num(x), num(y), num(next), num(y));
    }
    out += fmt::format("<polyline class=\"drift-trail\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
                       "stroke-width=\"2\"/>\n",
                       steps, kBlue);
    out += line(b.x, f.sy(bound), b.x + b.w, f.sy(bound),
                fmt::format("class=\"ref-bound\" stroke=\"{}\" stroke-width=\"2\" "
                            "stroke-dasharray=\"6 3\"",
                            kBlack));
    out += text(b.x + 4, f.sy(bound) - 4, fmt::format("bound {:.2f} mg", bound),
                "class=\"series-label\"");
    for (const auto& [atUs, mg] : trail) {
        const double x = f.sx(ago(atUs)), y = f.sy(mg);
        out += fmt::format("<g class=\"drift-point\"><title>{}: {:.3f} mg</title>\n",
                           formatTimestampUs(atUs), mg);
        out += mg > bound ? triangle(x, y, 6, attrs("point-over", kVermillion, "stroke=\"#000\""))
                          : circle(x, y, 4, attrs("point-under", kBlue, "stroke=\"#000\""));
        out += "</g>\n";
    }
    const double last = trail.back().second;
    out += text(b.x + 4, b.y + b.h + 52,
                fmt::format("{} points; now {:.3f} mg over {} orientations: {} (triangles: "
                            "above)",
                            trail.size(), last, data.driftOrientations,
                            last > bound ? "above the bound" : "within the bound"),
                "class=\"note\"");
    return out;
}

} // namespace

std::string driftPlot(const ReportData& data, const Box& b) {
    if (!data.driftTrail.empty())
        return driftTrailPlot(data, b);
    const std::string title = "Drift watch: RMS of |a| - g over the board's rests";
    if (!data.driftMg)
        return emptyPanel(b, title, "No estimate yet (the board has not rested), or no daemon");
    const double bound = data.driftBoundMg > 0 ? data.driftBoundMg : 1;
    const double hi = std::max(*data.driftMg, bound) * 1.3;
    Frame f{b.x, b.y, b.w, b.h, {}, {}, title, "RMS of |a| - g (mg)", ""};
    f.sx = Scale{0, hi, b.x, b.x + b.w};
    f.sy = Scale{0, 1, b.y + b.h, b.y};
    std::string out = axes(f, ticks(0, hi, 5), {});
    const bool over = *data.driftMg > bound;
    out += rect(b.x, b.y + b.h * 0.25, f.sx(*data.driftMg) - b.x, b.h * 0.5,
                attrs("bar bar-drift", over ? kVermillion : kBlue));
    out += line(f.sx(bound), b.y - 4, f.sx(bound), b.y + b.h + 4,
                fmt::format("class=\"ref-bound\" stroke=\"{}\" stroke-width=\"2.5\" "
                            "stroke-dasharray=\"6 3\"",
                            kBlack));
    out += text(f.sx(bound) + 4, b.y + 12, fmt::format("bound {:.2f} mg", bound),
                "class=\"series-label\"");
    out += text(b.x + 4, b.y + b.h + 52,
                fmt::format("{:.3f} mg over {} orientations: {}", *data.driftMg,
                            data.driftOrientations, over ? "above the bound" : "within the bound"),
                "class=\"note\"");
    return out;
}

std::string gyroPlot(const ReportData& data, const Box& b) {
    const std::string title = "Gyro bias: zero-rate output per axis";
    if (!data.gyro)
        return emptyPanel(b, title, "No gyro bias (none in the calibration, or no gyroscope)");
    const ReportGyro& g = *data.gyro;
    constexpr double kDegPerRad = 180 / M_PI;
    double extent = 0.5; // deg/s: a bias of a few tenths still reads
    for (int a = 0; a < 3; ++a)
        extent = std::max(extent,
                          (std::abs(g.biasRadS[a]) + (g.stderrRadS ? 2 * (*g.stderrRadS)[a] : 0)) *
                              kDegPerRad * 1.6); // room for the value labels
    Frame f{b.x, b.y, b.w, b.h, {}, {}, title, "axis", "bias (°/s)"};
    f.sx = Scale{0, 3, b.x, b.x + b.w};
    f.sy = Scale{-extent, extent, b.y + b.h, b.y};
    std::string out = axes(f, {}, ticks(-extent, extent, 4));
    const std::string_view colours[] = {kBlue, kVermillion, kGreen};
    const double slot = b.w / 3;
    for (int a = 0; a < 3; ++a) {
        const double deg = g.biasRadS[a] * kDegPerRad;
        const double x = f.sx(a) + slot * 0.3, cx = x + slot * 0.2;
        out += fmt::format("<g id=\"gyro-{}\">\n<title>{}: {:+.3f} °/s ({:+.5f} rad/s)</title>\n",
                           kAxisName[a], kAxisName[a], deg, g.biasRadS[a]);
        out += rect(x, f.sy(0), slot * 0.4, f.sy(deg) - f.sy(0),
                    attrs("bar bar-gyro", colours[a], "stroke=\"#000\""));
        if (g.stderrRadS) {
            const double e = 2 * (*g.stderrRadS)[a] * kDegPerRad;
            const char* whisker = "class=\"gyro-whisker\" stroke=\"#000\" stroke-width=\"1.5\"";
            out += line(cx, f.sy(deg - e), cx, f.sy(deg + e), whisker);
            for (double v : {deg - e, deg + e})
                out += line(cx - 5, f.sy(v), cx + 5, f.sy(v), whisker);
        }
        out += "</g>\n";
        out += text(cx, b.y + b.h + 16, kAxisName[a], "class=\"tick\" text-anchor=\"middle\"");
        out += text(cx, deg >= 0 ? f.sy(deg) - 6 : f.sy(deg) + 14, fmt::format("{:+.2f}", deg),
                    fmt::format("class=\"series-label gyro-value\" fill=\"{}\" "
                                "text-anchor=\"middle\"",
                                colours[a]));
    }
    out +=
        text(b.x, b.y + b.h + 52,
             fmt::format("{:+.5f} {:+.5f} {:+.5f} rad/s{}; from {}", g.biasRadS[0], g.biasRadS[1],
                         g.biasRadS[2], g.stderrRadS ? ", bars +-2 standard errors" : "", g.from),
             "class=\"note\"");
    return out;
}

std::string historyList(const ReportData& data, const Box& b) {
    std::string out =
        text(b.x, b.y - 14, "History: the calibrations kept, newest first", "class=\"plot-title\"");
    if (data.history.empty())
        return out + text(b.x, b.y + 10, "No history (offline, or none kept)", "class=\"note\"");
    double y = b.y + 8;
    for (const ReportHistoryEntry& e : data.history) {
        if (y > b.y + b.h)
            break;
        out += text(b.x, y,
                    fmt::format("{} {}  {}  {}", e.current ? "*" : " ",
                                formatTimestampUs(e.createdAtUs), e.id, e.method),
                    e.current ? "class=\"history current\"" : "class=\"history\"");
        y += 16;
    }
    return out;
}

} // namespace accel::cli
