// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/thermal.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>
#include <fmt/core.h>

#include "base/units.h"
#include "fit/gravity.h"
#include "fit/thermal_envelope.h"

namespace accel {

namespace {

// More bins than this are merged into wider ones: the fit is a few
// unknowns, and a long recording must not cost memory by its length.
constexpr size_t kMaxBins = 4096;

struct ThermalBin {
    double sumC = 0;
    Vec3 sum = Vec3::Zero();
    size_t count = 0;

    double temperatureC() const { return sumC / double(count); }
    Vec3 mean() const { return sum / double(count); }
};

// {constant, c1, c2} up to `degree`, by least squares weighted by the
// samples per bin, over the bins `use(i)` selects.
template <typename Select>
Eigen::Vector3d fitAxis(const std::vector<ThermalBin>& bins, double referenceC, int axis,
                        unsigned degree, Select use) {
    const Eigen::Index columns = Eigen::Index(degree) + 1;
    size_t rows = 0;
    for (size_t i = 0; i < bins.size(); ++i)
        rows += use(i) ? 1 : 0;
    Eigen::MatrixXd design(Eigen::Index(rows), columns);
    Eigen::VectorXd target{Eigen::Index(rows)};
    Eigen::Index row = 0;
    for (size_t i = 0; i < bins.size(); ++i) {
        if (!use(i))
            continue;
        const double weight = std::sqrt(double(bins[i].count));
        const double x = bins[i].temperatureC() - referenceC;
        for (Eigen::Index c = 0; c < columns; ++c)
            design(row, c) = weight * std::pow(x, double(c));
        target(row) = weight * bins[i].mean()[axis];
        ++row;
    }
    Eigen::Vector3d coefficients = Eigen::Vector3d::Zero();
    coefficients.head(columns) = design.colPivHouseholderQr().solve(target);
    return coefficients;
}

double evaluate(const Eigen::Vector3d& c, double x) {
    return c[0] + c[1] * x + c[2] * x * x;
}

// RMS over all bins of the error at each bin by the fit of the folds that
// did not hold it.
double heldOutRms(const std::vector<ThermalBin>& bins, double referenceC, int axis, unsigned degree,
                  unsigned folds) {
    double sum = 0;
    double weight = 0;
    for (unsigned fold = 0; fold < folds; ++fold) {
        const Eigen::Vector3d c =
            fitAxis(bins, referenceC, axis, degree, [&](size_t i) { return i % folds != fold; });
        for (size_t i = fold; i < bins.size(); i += folds) {
            const double e =
                bins[i].mean()[axis] - evaluate(c, bins[i].temperatureC() - referenceC);
            sum += double(bins[i].count) * e * e;
            weight += double(bins[i].count);
        }
    }
    return std::sqrt(sum / weight);
}

} // namespace

Vec3 ThermalDrift::offsetAt(double temperatureC) const {
    const double x = std::clamp(temperatureC, minC, maxC) - referenceC;
    Vec3 d;
    for (int a = 0; a < 3; ++a)
        d[a] = coefficients[a][0] * x + coefficients[a][1] * x * x;
    return d;
}

Vec3 ThermalDrift::changeSince(double baseC, double temperatureC) const {
    if (!std::isfinite(temperatureC))
        return Vec3::Zero();
    Vec3 change = offsetAt(temperatureC);
    if (std::isfinite(baseC))
        change -= offsetAt(baseC);
    return change;
}

Vec3 ThermalDrift::largestCorrectionAtC() const {
    const Vec3 zero = offsetAt(referenceC);
    Vec3 where;
    for (int a = 0; a < 3; ++a) {
        // A quadratic on [minC, maxC] is largest at an end or at its vertex.
        std::vector<double> candidates{minC, maxC};
        const double c1 = coefficients[a][0], c2 = coefficients[a][1];
        if (c2 != 0)
            candidates.push_back(std::clamp(referenceC - c1 / (2 * c2), minC, maxC));
        double best = -1;
        for (double t : candidates) {
            const double v = std::abs(offsetAt(t)[a] - zero[a]);
            if (v > best) {
                best = v;
                where[a] = t;
            }
        }
    }
    return where;
}

Vec3 ThermalDrift::largestCorrection() const {
    const Vec3 where = largestCorrectionAtC();
    const Vec3 zero = offsetAt(referenceC);
    Vec3 out;
    for (int a = 0; a < 3; ++a)
        out[a] = std::abs(offsetAt(where[a])[a] - zero[a]);
    return out;
}

std::optional<std::string> checkThermalEnvelope(const ThermalDrift& drift,
                                                const ThermalEnvelope& envelope) {
    const Vec3 largest = drift.largestCorrection();
    const Vec3 where = drift.largestCorrectionAtC();
    const ThermalQuantity& q = envelope.quantity;
    for (int a = 0; a < 3; ++a) {
        if (!(largest[a] <= envelope.maxOffsetChange[a]))
            return fmt::format("it would correct the {} {} by {:.{}f} {} at {:.1f} degC "
                               "(against {:.1f} degC), beyond the {}'s datasheet envelope of "
                               "+-{:.0f} {} over {:.0f}..{:.0f} degC ({})",
                               kAxisName[a], q.what, largest[a] / q.perUnit, q.digits, q.unit,
                               where[a], drift.referenceC, envelope.chip,
                               envelope.maxOffsetChange[a] / q.perUnit, q.unit, envelope.fromC,
                               envelope.toC, envelope.source);
    }
    return std::nullopt;
}

Result<ThermalFit> fitThermalDrift(std::span<const ThermalSample> samples, double referenceC,
                                   const ThermalFitOptions& options) {
    ThermalFit result;
    if (!std::isfinite(referenceC))
        return fail(ErrorKind::InvalidArgs,
                    "the calibration's temperature is unknown: calibrate again with a "
                    "temperature reading first");
    double lowC = INFINITY;
    double highC = -INFINITY;
    for (const ThermalSample& s : samples) {
        if (!std::isfinite(s.temperatureC) || !s.acceleration.allFinite()) {
            ++result.dropped;
            continue;
        }
        lowC = std::min(lowC, s.temperatureC);
        highC = std::max(highC, s.temperatureC);
        ++result.samples;
    }
    result.spanC = result.samples > 0 ? highC - lowC : 0;
    if (!(result.spanC >= options.minSpanC))
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("the recording spans {:.1f} degC; thermal compensation needs "
                                "at least {:.0f} degC of warming or cooling",
                                result.spanC, options.minSpanC));

    const double binC = std::max(options.binC, result.spanC / double(kMaxBins - 1));
    std::vector<ThermalBin> bins(size_t(std::floor(result.spanC / binC)) + 1);
    for (const ThermalSample& s : samples) {
        if (!std::isfinite(s.temperatureC) || !s.acceleration.allFinite())
            continue;
        ThermalBin& bin = bins[std::min(bins.size() - 1, size_t((s.temperatureC - lowC) / binC))];
        bin.sumC += s.temperatureC;
        bin.sum += s.acceleration;
        ++bin.count;
    }
    std::erase_if(bins, [](const ThermalBin& b) { return b.count == 0; });
    result.bins = bins.size();
    const unsigned folds = std::max(2u, options.folds);
    if (bins.size() < 3 * size_t(folds))
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("only {} temperatures of {:.2f} degC were seen; the fit needs "
                                "{} (a recording that changes temperature smoothly has them)",
                                bins.size(), binC, 3 * folds));

    ThermalDrift& drift = result.drift;
    drift.referenceC = referenceC;
    result.recordedLowC = lowC;
    result.recordedHighC = highC;
    // The offset at T0 is measured only when the recording reaches it; else
    // curvature fitted over the recording would be extrapolated to T0.
    result.tied = lowC - referenceC <= kThermalTieC && referenceC - highC <= kThermalTieC;
    // Between T0 and the recording, d is interpolated towards zero at T0.
    drift.minC = std::min(lowC, referenceC);
    drift.maxC = std::max(highC, referenceC);
    for (int a = 0; a < 3; ++a) {
        const double constant = heldOutRms(bins, referenceC, a, 0, folds);
        const double linear = heldOutRms(bins, referenceC, a, 1, folds);
        const double quadratic = heldOutRms(bins, referenceC, a, 2, folds);
        const bool curved = result.tied && quadratic < (1.0 - options.quadraticGain) * linear;
        drift.degree[a] = curved ? 2 : 1;
        result.heldOutUncompensated[a] = constant;
        result.heldOutCompensated[a] = curved ? quadratic : linear;
        const Eigen::Vector3d c =
            fitAxis(bins, referenceC, a, drift.degree[a], [](size_t) { return true; });
        drift.coefficients[a] = {c[1], c[2]};
    }

    const ThermalEnvelope& envelope = thermalEnvelopeFor(options.device, options.sensor);
    const ThermalQuantity& q = envelope.quantity;
    const double maxResidual = options.maxResidual > 0 ? options.maxResidual : q.stillResidual;
    if (result.heldOutCompensated.maxCoeff() > maxResidual)
        return fail(ErrorKind::InvalidArgs,
                    fmt::format("the readings scatter by {:.{}f} {} around the drift: the board "
                                "moved or was not still during the recording",
                                result.heldOutCompensated.maxCoeff() / q.perUnit, q.digits,
                                q.unit));
    for (int a = 0; a < 3; ++a) {
        for (double t : {lowC, highC}) {
            const double slope =
                drift.coefficients[a][0] + 2 * drift.coefficients[a][1] * (t - referenceC);
            if (std::abs(slope) > q.plausibleSlope) {
                result.warnings.push_back(
                    fmt::format("the {} {} drifts by {:.{}f} {}/degC at {:.1f} degC, more than an "
                                "MPU6050's datasheet allows: check that nothing else changed",
                                kAxisName[a], q.what, slope / q.perUnit, q.digits + 1, q.unit, t));
                break;
            }
        }
    }
    const double nearC = referenceC < lowC ? lowC : highC;
    if (const auto beyond = checkThermalEnvelope(drift, envelope))
        return fail(
            ErrorKind::InvalidArgs,
            fmt::format("the thermal model is refused: {}. {}", *beyond,
                        result.tied
                            ? "The recording does not show a drift this part can have: record "
                              "again with the board resting undisturbed in one orientation"
                            : fmt::format("The recording ({:.1f}-{:.1f} degC) does not reach the "
                                          "calibration's {:.1f} degC, so the slope of {:.1f} "
                                          "degC was extended over {:.1f} degC: record while the "
                                          "board warms or cools through {:.1f} degC (start at "
                                          "the calibration's temperature), or calibrate at the "
                                          "recording's temperature",
                                          lowC, highC, referenceC, result.spanC,
                                          std::abs(nearC - referenceC), referenceC)));
    if (!result.tied)
        result.warnings.push_back(fmt::format(
            "the recording ({:.1f}-{:.1f} degC) does not reach the calibration's {:.1f} degC: the "
            "{} there cannot be tied by measurement, so the model is a straight line through "
            "{:.1f} degC with the recorded slope (no curvature), extended over {:.1f} degC; "
            "record through {:.1f} degC to measure it",
            lowC, highC, referenceC, q.what, referenceC, std::abs(nearC - referenceC), referenceC));
    return result;
}

} // namespace accel
