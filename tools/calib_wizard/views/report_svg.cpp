// SPDX-License-Identifier: LGPL-2.1-or-later
#include "views/report_svg.h"

#include <cmath>

#include <fmt/format.h>

namespace accel::cli::svg {

namespace {

// The length of the valid UTF-8 sequence at s[i], 0 if there is none.
size_t utf8Length(std::string_view s, size_t i) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
    if (n == 0 || i + n > s.size())
        return 0;
    for (size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80)
            return 0;
    return n;
}

std::string fmtTick(double v) {
    if (v == 0)
        return "0";
    return fmt::format("{:g}", std::abs(v) < 1e-9 ? 0.0 : v);
}

} // namespace

std::string xmlText(std::string_view text, size_t maxBytes) {
    std::string out;
    for (size_t i = 0; i < text.size() && i < maxBytes;) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c >= 0x80) {
            const size_t n = utf8Length(text, i);
            out += n ? std::string(text.substr(i, n)) : std::string("?");
            i += n ? n : 1;
            continue;
        }
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&#39;";
            break;
        default:
            out += c < 0x20 || c == 0x7f ? '?' : char(c);
        }
        ++i;
    }
    return out;
}

std::string num(double value) {
    return std::isfinite(value) ? fmt::format("{:.2f}", value) : "0";
}

std::vector<double> ticks(double lo, double hi, int count) {
    if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi))
        return {lo};
    const double raw = (hi - lo) / count;
    const double magnitude = std::pow(10, std::floor(std::log10(raw)));
    double step = magnitude;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * magnitude >= raw) {
            step = m * magnitude;
            break;
        }
    std::vector<double> out;
    for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9 && out.size() < 50;
         t += step)
        out.push_back(std::abs(t) < step * 1e-9 ? 0 : t);
    return out;
}

std::string text(double x, double y, std::string_view content, std::string_view attrs) {
    return fmt::format("<text x=\"{}\" y=\"{}\" {}>{}</text>\n", num(x), num(y), attrs,
                       xmlText(content));
}

std::string line(double x1, double y1, double x2, double y2, std::string_view attrs) {
    return fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {}/>\n", num(x1), num(y1),
                       num(x2), num(y2), attrs);
}

std::string rect(double x, double y, double w, double h, std::string_view attrs) {
    if (w < 0) {
        x += w;
        w = -w;
    }
    if (h < 0) {
        y += h;
        h = -h;
    }
    return fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {}/>\n", num(x), num(y),
                       num(w), num(h), attrs);
}

std::string circle(double cx, double cy, double r, std::string_view attrs) {
    return fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {}/>\n", num(cx), num(cy), num(r),
                       attrs);
}

std::string triangle(double cx, double cy, double r, std::string_view attrs) {
    return fmt::format("<polygon points=\"{},{} {},{} {},{}\" {}/>\n", num(cx), num(cy - r),
                       num(cx - r * 0.87), num(cy + r * 0.5), num(cx + r * 0.87), num(cy + r * 0.5),
                       attrs);
}

std::string axes(const Frame& f, const std::vector<double>& xTicks,
                 const std::vector<double>& yTicks) {
    std::string out;
    out += text(f.x + f.w / 2, f.y - 14, f.title, "class=\"plot-title\" text-anchor=\"middle\"");
    for (double t : yTicks) {
        const double y = f.sy(t);
        out += line(f.x, y, f.x + f.w, y, t == 0 ? "class=\"zero\"" : "class=\"grid\"");
        out += text(f.x - 6, y + 4, fmtTick(t), "class=\"tick\" text-anchor=\"end\"");
    }
    for (double t : xTicks) {
        const double x = f.sx(t);
        out += line(x, f.y + f.h, x, f.y + f.h + 5, "class=\"axis\"");
        out += text(x, f.y + f.h + 18, fmtTick(t), "class=\"tick\" text-anchor=\"middle\"");
    }
    out += rect(f.x, f.y, f.w, f.h, "class=\"frame\"");
    out += text(f.x + f.w / 2, f.y + f.h + 36, f.xTitle,
                "class=\"axis-title\" text-anchor=\"middle\"");
    out += fmt::format("<text class=\"axis-title\" text-anchor=\"middle\" "
                       "transform=\"translate({} {}) rotate(-90)\">{}</text>\n",
                       num(f.x - 44), num(f.y + f.h / 2), xmlText(f.yTitle));
    return out;
}

} // namespace accel::cli::svg
