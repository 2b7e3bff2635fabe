# SPDX-License-Identifier: LGPL-2.1-or-later
"""The die temperature of the simulated MPU6050 and what it does to the
accelerometer (docs/emulator.md, "Temperature").

    T(t) = ambient(t) + rise * (1 - exp(-(t - t_on) / tau))

ambient(t) is a scripted curve (piecewise linear through (time, degC)
points, held after the last one) and the second term the chip's own
warm-up after power-on.  Against the reference temperature (25 degC, where
S_true and O_true hold) the output moves as the datasheet allows
(PS-MPU-6000A section 6.2: zero-g change +-35 mg for x, y and +-60 mg for z
over 0-70 degC, sensitivity +-0.02 %/degC):

    V(T) = (1 + k dT) S_true^-1 A + O_true + (c1 dT + c2 dT^2) g0,   dT = T - 25

The temperature register reads what the driver's in_temp_offset/scale turn
back into T: raw = T * 1000 / 2.941176 - 12420 (the datasheet's
T = raw / 340 + 36.53).
"""

import math
import random

G0 = 9.80665
REFERENCE_C = 25.0
TEMP_OFFSET = 12420       # in_temp_offset
TEMP_SCALE_MILLI = 2.941176  # in_temp_scale, m degC per LSB
OPERATING_C = (-40.0, 85.0)  # the part's operating range
MAX_DRIFT_MG = 10.0       # per degC (and per degC^2): bounds what a command may set
MAX_SENSITIVITY_PPM = 2000.0
MAX_CURVE_POINTS = 64
MAX_TAU_S = 1e6


def raw_from_celsius(temp_c):
    raw = round(temp_c * 1000.0 / TEMP_SCALE_MILLI - TEMP_OFFSET)
    return max(-32768, min(32767, raw))


def celsius_from_raw(raw):
    return (raw + TEMP_OFFSET) * TEMP_SCALE_MILLI / 1000.0


def default_coefficients(seed):
    """A part within the datasheet, from its own generator (so that the
    seed's S_true, O_true and noise stay what they always were)."""
    rng = random.Random(seed ^ 0x7E4F)
    drift = [rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.7, 0.7)]
    return {"offset_drift_mg_per_c": drift, "offset_drift_mg_per_c2": [0.0, 0.0, 0.0],
            "sensitivity_drift_ppm_per_c": rng.uniform(-150.0, 150.0)}


def _finite(value, lo, hi, what):
    value = float(value)
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError("%s must be within %g..%g" % (what, lo, hi))
    return value


class ThermalModel:
    def __init__(self, settings, now):
        """settings: the truth file's "thermal" object (ambient_c,
        warmup_rise_c, warmup_tau_s and the coefficients); now: seconds on
        the simulator's monotonic clock, taken as power-on."""
        self.settings = dict(settings)
        self.reset(now)

    def reset(self, now):
        s = self.settings
        self.curve = [(now, float(s.get("ambient_c", REFERENCE_C)))]
        self.power_on = now
        self.rise = float(s.get("warmup_rise_c", 0.0))
        self.tau = float(s.get("warmup_tau_s", 300.0))
        self.c1 = [float(v) for v in s.get("offset_drift_mg_per_c", (0, 0, 0))]
        self.c2 = [float(v) for v in s.get("offset_drift_mg_per_c2", (0, 0, 0))]
        self.k_ppm = float(s.get("sensitivity_drift_ppm_per_c", 0.0))

    def power_cycle(self, now):
        """The chip was powered again (a plug): it starts cold again."""
        self.power_on = now

    # ----- the curve ----------------------------------------------------

    def ambient_c(self, t):
        points = self.curve
        if t <= points[0][0]:
            return points[0][1]
        for (t0, c0), (t1, c1) in zip(points, points[1:]):
            if t <= t1:
                return c0 + (c1 - c0) * (t - t0) / (t1 - t0)
        return points[-1][1]

    def die_c(self, t):
        warm = 0.0
        if self.rise and t > self.power_on:
            warm = self.rise * (1.0 - math.exp(-(t - self.power_on) / self.tau))
        return self.ambient_c(t) + warm

    def raw(self, t, rng=None):
        """TEMP_OUT for time t; rng adds the register's +-2 LSB of noise."""
        value = raw_from_celsius(self.die_c(t))
        if rng is not None:
            value = max(-32768, min(32767, value + rng.randint(-2, 2)))
        return value

    # ----- the effect on the accelerometer -------------------------------

    def gain(self, temp_c):
        return 1.0 + self.k_ppm * 1e-6 * (temp_c - REFERENCE_C)

    def offset_shift(self, temp_c):
        """m/s^2 per axis added to O_true at temp_c."""
        d = temp_c - REFERENCE_C
        return [(a * d + b * d * d) * 1e-3 * G0 for a, b in zip(self.c1, self.c2)]

    # ----- the control command ------------------------------------------

    def command(self, args, now):
        """`temperature ...` (see docs/emulator.md).  Returns None for a
        setter (the caller replies with the mark) or the status object."""
        if not args:
            return self.status(now)
        sub, rest = args[0], args[1:]
        if sub == "set" and len(rest) == 1:
            self.curve = [(now, _finite(rest[0], *OPERATING_C, what="temperature"))]
        elif sub == "ramp" and len(rest) == 2:
            target = _finite(rest[0], *OPERATING_C, what="temperature")
            seconds = _finite(rest[1], 0.001, MAX_TAU_S, what="ramp seconds")
            self.curve = [(now, self.ambient_c(now)), (now + seconds, target)]
        elif sub == "curve" and rest and len(rest) % 2 == 0:
            if len(rest) // 2 > MAX_CURVE_POINTS:
                raise ValueError("at most %d curve points" % MAX_CURVE_POINTS)
            points = [(now, self.ambient_c(now))]
            for i in range(0, len(rest), 2):
                t = now + _finite(rest[i], 0.0, MAX_TAU_S, what="curve time")
                c = _finite(rest[i + 1], *OPERATING_C, what="temperature")
                if t < points[-1][0] or (t == points[-1][0] and i > 0):
                    raise ValueError("curve times must increase")
                if t == points[-1][0]:
                    points[-1] = (t, c)
                else:
                    points.append((t, c))
            self.curve = points
        elif sub == "warmup" and len(rest) in (1, 2):
            rise = _finite(rest[0], -40.0, 60.0, what="warm-up rise")
            if len(rest) == 2:
                self.tau = _finite(rest[1], 0.01, MAX_TAU_S, what="warm-up time constant")
            self.rise = rise
            # Powered on now: the die starts at ambient and warms from here.
            self.power_on = now
        elif sub == "drift" and len(rest) in (3, 6):
            values = [_finite(v, -MAX_DRIFT_MG, MAX_DRIFT_MG, what="drift (mg/degC)")
                      for v in rest]
            self.c1 = values[:3]
            self.c2 = values[3:] if len(values) == 6 else [0.0, 0.0, 0.0]
        elif sub == "sensitivity" and len(rest) == 1:
            self.k_ppm = _finite(rest[0], -MAX_SENSITIVITY_PPM, MAX_SENSITIVITY_PPM,
                                 what="sensitivity drift (ppm/degC)")
        else:
            raise ValueError("usage: temperature [set C | ramp C SECONDS | curve T C... | "
                             "warmup RISE [TAU] | drift X Y Z [QX QY QZ] | sensitivity PPM]")
        return None

    def status(self, now):
        temp = self.die_c(now)
        return {
            "die_c": temp, "ambient_c": self.ambient_c(now), "raw": raw_from_celsius(temp),
            "warmup_rise_c": self.rise, "warmup_tau_s": self.tau,
            "since_power_on_s": now - self.power_on,
            "curve": [[t - now, c] for t, c in self.curve],
            "offset_drift_mg_per_c": self.c1, "offset_drift_mg_per_c2": self.c2,
            "sensitivity_drift_ppm_per_c": self.k_ppm,
            "offset_shift_mg": [v / G0 * 1e3 for v in self.offset_shift(temp)],
        }
