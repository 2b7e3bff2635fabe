// SPDX-License-Identifier: LGPL-2.1-or-later
#include "sensor/correction.h"

namespace accel {

Reading Correction::apply(const Sample& sample, uint64_t seq) const {
    Reading reading;
    reading.seq = seq;
    reading.timestampNs = sample.timestampNs;
    reading.counts = sample.counts;
    reading.temperatureC = sample.temperatureC;
    const Vec3 v = Vec3(sample.counts[0], sample.counts[1], sample.counts[2]) * scale;
    Vec3 offset = model.O;
    if (thermal)
        offset += thermal->changeSince(calibrationTemperatureC, sample.temperatureC);
    Vec3 a = model.S * (v - offset);
    if (mountMatrix)
        a = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mountMatrix->data()) * a;
    reading.raw = {v.x(), v.y(), v.z()};
    reading.corrected = {a.x(), a.y(), a.z()};
    if (sample.gyroCounts && gyroScale > 0) {
        const std::array<int16_t, 3>& g = *sample.gyroCounts;
        Vec3 w = Vec3(g[0], g[1], g[2]) * gyroScale;
        reading.gyroRaw = {w.x(), w.y(), w.z()};
        reading.gyroCounts = g;
        if (gyroBias)
            w -= *gyroBias;
        if (gyroThermal)
            w -= gyroThermal->changeSince(gyroBiasTemperatureC, sample.temperatureC);
        if (gyroAxes)
            w = *gyroAxes * w;
        reading.gyro = std::array<double, 3>{w.x(), w.y(), w.z()};
    }
    return reading;
}

} // namespace accel
