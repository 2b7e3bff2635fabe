// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "capture/capture.h"

namespace accel {

namespace {

using nlohmann::json;

/*
 * nlohmann's DOM parser, with the error kept instead of thrown: its
 * message carries the line and column ("at line 3, column 14").
 */
class DomParser : public nlohmann::detail::json_sax_dom_parser<json> {
public:
    explicit DomParser(json& document) : json_sax_dom_parser(document, false) {}

    bool parse_error(std::size_t /*position*/, const std::string& /*lastToken*/,
                     const nlohmann::detail::exception& ex) {
        error_ = ex.what();
        return false;
    }

    const std::string& error() const { return error_; }

private:
    std::string error_;
};

// A sample entry: a number, or NaN for anything else (string, null, bool)
// so that the screening counts and drops it instead of refusing the file.
double sampleValue(const json& value) {
    if (value.is_number())
        return value.get<double>();
    return std::nan("");
}

Result<double> positiveNumber(const json& doc, const char* key, bool required) {
    const auto it = doc.find(key);
    if (it == doc.end()) {
        if (required)
            return fail(-EINVAL, fmt::format("missing \"{}\"", key));
        return 0.0;
    }
    if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() <= 0)
        return fail(-EINVAL, fmt::format("\"{}\" must be a positive number", key));
    return it->get<double>();
}

Result<RawPose> parsePose(const json& entry, size_t index) {
    if (!entry.is_object())
        return fail(-EINVAL, fmt::format("pose {} is not an object", index + 1));
    RawPose pose;
    if (const auto label = entry.find("label"); label != entry.end()) {
        if (!label->is_string())
            return fail(-EINVAL, fmt::format("pose {}: \"label\" must be a string", index + 1));
        pose.label = label->get<std::string>();
    }
    const auto samples = entry.find("samples");
    if (samples == entry.end() || !samples->is_array())
        return fail(-EINVAL, fmt::format("pose {}: \"samples\" must be an array", index + 1));
    if (samples->empty())
        return fail(-EINVAL, fmt::format("pose {} has no samples", index + 1));
    pose.counts.reserve(samples->size());
    for (size_t i = 0; i < samples->size(); ++i) {
        const json& sample = (*samples)[i];
        if (!sample.is_array() || sample.size() != 3)
            return fail(-EINVAL,
                        fmt::format("pose {}, sample {}: expected [x, y, z]", index + 1, i + 1));
        pose.counts.push_back(
            {sampleValue(sample[0]), sampleValue(sample[1]), sampleValue(sample[2])});
    }
    return pose;
}

// Integral counts are written as integers: the file stays compact and reads
// back bit-identical; anything else (NaN, fractions) as what it is.
json countValue(double value) {
    if (!std::isfinite(value))
        return nullptr;
    if (value == std::trunc(value) && std::abs(value) < 1e15)
        return static_cast<int64_t>(value);
    return value;
}

} // namespace

Result<Capture> parseCaptureJson(std::string_view text) {
    json doc;
    DomParser parser(doc);
    if (!json::sax_parse(text.begin(), text.end(), &parser) || doc.is_discarded())
        return fail(-EINVAL, "Failed to parse capture: " + parser.error());
    if (!doc.is_object())
        return fail(-EINVAL, "Failed to parse capture: not a JSON object");

    const auto format = doc.find("format");
    if (format == doc.end() || !format->is_string())
        return fail(-EINVAL, "Failed to parse capture: missing \"format\"");
    if (format->get<std::string>() != kCaptureFormat)
        return fail(-EINVAL, fmt::format("Failed to parse capture: format \"{}\" is not \"{}\"",
                                         format->get<std::string>(), kCaptureFormat));

    Capture capture;
    const auto scale = positiveNumber(doc, "scale", true);
    if (!scale)
        return fail(scale.error(), "Failed to parse capture");
    capture.scale = *scale;
    if (doc.contains("g")) {
        const auto g = positiveNumber(doc, "g", true);
        if (!g)
            return fail(g.error(), "Failed to parse capture");
        capture.gravity = *g;
    }
    const auto rate = positiveNumber(doc, "rate_hz", false);
    if (!rate)
        return fail(rate.error(), "Failed to parse capture");
    capture.rateHz = *rate;
    if (const auto device = doc.find("device"); device != doc.end()) {
        if (!device->is_string())
            return fail(-EINVAL, "Failed to parse capture: \"device\" must be a string");
        capture.device = device->get<std::string>();
    }

    const auto poses = doc.find("poses");
    if (poses == doc.end() || !poses->is_array())
        return fail(-EINVAL, "Failed to parse capture: \"poses\" must be an array");
    if (poses->empty())
        return fail(-EINVAL, "Failed to parse capture: no poses");
    for (size_t i = 0; i < poses->size(); ++i) {
        auto pose = parsePose((*poses)[i], i);
        if (!pose)
            return fail(pose.error(), "Failed to parse capture");
        capture.poses.push_back(std::move(*pose));
    }
    return capture;
}

std::string formatCaptureJson(const Capture& capture) {
    json doc = json::object();
    doc["format"] = kCaptureFormat;
    doc["scale"] = capture.scale;
    if (capture.gravity)
        doc["g"] = *capture.gravity;
    if (capture.rateHz > 0)
        doc["rate_hz"] = capture.rateHz;
    if (!capture.device.empty())
        doc["device"] = capture.device;
    json poses = json::array();
    for (const RawPose& pose : capture.poses) {
        json samples = json::array();
        for (const auto& c : pose.counts)
            samples.push_back(json::array({countValue(c[0]), countValue(c[1]), countValue(c[2])}));
        poses.push_back(json{{"label", pose.label}, {"samples", std::move(samples)}});
    }
    doc["poses"] = std::move(poses);
    return doc.dump() + "\n";
}

} // namespace accel
