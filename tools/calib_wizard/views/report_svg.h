// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>
#include <string_view>
#include <vector>

/*
 * The little of SVG the report needs, written as text: the picture stays
 * text (searchable, diffable, a few kB) and needs no library.  Every string
 * that reaches the document goes through xmlText(): the labels and ids come
 * from files.
 */
namespace accel::cli::svg {

// The Okabe-Ito palette: told apart with every common colour-vision
// deficiency; each series also has its own marker or dash for print.
inline constexpr std::string_view kBlack = "#000000";
inline constexpr std::string_view kOrange = "#E69F00";
inline constexpr std::string_view kSkyBlue = "#56B4E9";
inline constexpr std::string_view kGreen = "#009E73";
inline constexpr std::string_view kBlue = "#0072B2";
inline constexpr std::string_view kVermillion = "#D55E00";
inline constexpr std::string_view kPurple = "#CC79A7";
inline constexpr std::string_view kGrey = "#999999";

// Text for XML content and attribute values: & < > " ' escaped, control
// characters and invalid UTF-8 replaced by '?', at most `maxBytes`.
std::string xmlText(std::string_view text, size_t maxBytes = 200);

// A number for an attribute: fixed, two decimals, "0" for non-finite.
std::string num(double value);

// A linear map from data to picture coordinates.
struct Scale {
    double d0 = 0, d1 = 1, p0 = 0, p1 = 1;
    double operator()(double d) const {
        return d1 == d0 ? p0 : p0 + (d - d0) * (p1 - p0) / (d1 - d0);
    }
};

// About `count` round tick values covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int count = 5);

// Elements.  `attrs` is extra attribute text of our own making.
std::string text(double x, double y, std::string_view content, std::string_view attrs = {});
std::string line(double x1, double y1, double x2, double y2, std::string_view attrs);
std::string rect(double x, double y, double w, double h, std::string_view attrs);
std::string circle(double cx, double cy, double r, std::string_view attrs);
// An upward triangle centred on (cx, cy).
std::string triangle(double cx, double cy, double r, std::string_view attrs);

// A plot's frame: title above, axis titles (with units), ticks and grid.
struct Frame {
    double x = 0, y = 0, w = 0, h = 0; // the plotting area
    Scale sx, sy;
    std::string title, xTitle, yTitle;
};
std::string axes(const Frame& frame, const std::vector<double>& xTicks,
                 const std::vector<double>& yTicks);

} // namespace accel::cli::svg
