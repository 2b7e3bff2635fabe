// SPDX-License-Identifier: LGPL-2.1-or-later
#include "fit/design.h"

#include <limits>

#include "fit/residual.h"

namespace accel {

double designConditioning(std::span<const Vec3> directions) {
    if (directions.size() < 9)
        return std::numeric_limits<double>::infinity();

    /*
     * At the nominal model every pose reads its own unit direction, so this
     * is the conditioning the fit would see on an ideal sensor: a property of
     * the design alone, available before any data is taken.
     */
    fit::Hessian jtj = fit::Hessian::Zero();
    const CalibrationModel nominal;
    fit::Row row;
    for (const Vec3& d : directions) {
        const double length = d.norm();
        if (!(length > 0) || !d.allFinite())
            return std::numeric_limits<double>::infinity();
        fit::residualAndGradient(nominal, d / length, row);
        jtj.noalias() += row.transpose() * row;
    }
    return fit::conditionNumber(jtj);
}

} // namespace accel
