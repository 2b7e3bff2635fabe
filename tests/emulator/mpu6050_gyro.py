# SPDX-License-Identifier: LGPL-2.1-or-later
"""The simulated MPU6050's gyroscope and the board's rotation (docs/emulator.md,
"Gyroscope").

The board's attitude is the direction of the specific force in the sensor
frame (what `orient` sets).  A rotation at angular velocity w (rad/s, sensor
frame) moves that world-fixed direction as dd/dt = -w x d, so a `turn` from
d0 to d1 over T seconds rotates about n = d0 x d1 / |d0 x d1| at
w = -(angle / T) n, and a `rotate W T` spins the board at W for T seconds.
The rate holds for sample times t0 <= t < t0 + T: integrating the samples
with forward rectangles (each sample times one period) gives exactly the
rotation when T is a whole number of periods.

The gyro reads, per PS-MPU-6000A section 6.1 (initial zero-rate output
+-20 deg/s, its variation over temperature, sensitivity +-3 %, cross-axis
+-2 %, 0.005 deg/s/sqrt(Hz) of noise):

    W = G w + b + c (T - 25 degC)        (rad/s)
    counts = round(W / in_anglvel_scale + noise), clipped to int16
"""

import math
import random

REFERENCE_C = 25.0
NOISE_DENSITY_DPS = 0.005  # deg/s/sqrt(Hz), datasheet
DEG = math.pi / 180.0
MAX_RATE = 40.0  # rad/s (~2300 deg/s, past the largest full scale): bounds a command
MAX_SECONDS = 3600.0


def default_truth(seed):
    """A gyro within the datasheet, from its own generator (so that the
    seed's accelerometer and thermal truth stay what they always were)."""
    rng = random.Random(seed ^ 0x6A70)
    gain = [[0.0] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            gain[i][j] = 1.0 + rng.uniform(-0.025, 0.025) if i == j else rng.uniform(-0.01, 0.01)
    return {
        "bias": [rng.uniform(-3.0, 3.0) * DEG for _ in range(3)],
        "gain": gain,
        "bias_temp_coef": [rng.uniform(-0.02, 0.02) * DEG for _ in range(3)],
        "noise_density": NOISE_DENSITY_DPS * DEG,
        "reference_c": REFERENCE_C,
        "model": "W = gain w + bias + bias_temp_coef (T - 25 degC) (rad/s); "
                 "counts = W / in_anglvel_scale",
    }


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def normalized(v):
    n = math.sqrt(dot(v, v))
    return [x / n for x in v]


def rotate(v, axis, angle):
    """Rodrigues: v rotated by angle (rad) about the unit vector axis."""
    c, s = math.cos(angle), math.sin(angle)
    k_x_v = cross(axis, v)
    k_dot_v = dot(axis, v)
    return [v[i] * c + k_x_v[i] * s + axis[i] * k_dot_v * (1 - c) for i in range(3)]


def _finite(value, limit, what):
    value = float(value)
    if not (math.isfinite(value) and abs(value) <= limit):
        raise ValueError("%s must be finite and within +-%g" % (what, limit))
    return value


class Motion:
    """The board's attitude and angular velocity as functions of time (the
    simulator's monotonic clock, seconds): a rest, or one rotation at a
    constant rate from a start time, then a rest at where it ended."""

    def __init__(self, direction):
        self.set(direction)

    def set(self, direction):
        self.start_dir = normalized(direction)
        self.t0 = 0.0
        self.seconds = 0.0
        self.omega = [0.0, 0.0, 0.0]

    def at(self, t):
        """(direction, angular velocity) at time t."""
        if not self.seconds or t < self.t0:
            return self.start_dir, [0.0, 0.0, 0.0]
        moving = t < self.t0 + self.seconds
        elapsed = (t - self.t0) if moving else self.seconds
        speed = math.sqrt(dot(self.omega, self.omega))
        axis = [-w / speed for w in self.omega]
        d = rotate(self.start_dir, axis, speed * elapsed)
        return d, (list(self.omega) if moving else [0.0, 0.0, 0.0])

    def rotate(self, t0, omega, seconds):
        """Spin at omega (rad/s, sensor frame) for seconds from t0."""
        omega = [_finite(w, MAX_RATE, "angular rate (rad/s)") for w in omega]
        seconds = _finite(seconds, MAX_SECONDS, "seconds")
        if seconds <= 0:
            raise ValueError("seconds must be > 0")
        start, _ = self.at(t0)
        self.start_dir = start
        self.t0 = t0
        if dot(omega, omega) == 0:
            self.seconds = 0.0
            self.omega = [0.0, 0.0, 0.0]
            return
        self.seconds = seconds
        self.omega = omega

    def turn(self, t0, target, seconds):
        """Rotate from the attitude at t0 to `target` by the shortest way."""
        target = [_finite(x, 1e6, "direction") for x in target]
        if not dot(target, target) > 0:
            raise ValueError("the direction must not be zero")
        target = normalized(target)
        seconds = _finite(seconds, MAX_SECONDS, "seconds")
        if seconds <= 0:
            raise ValueError("seconds must be > 0")
        start, _ = self.at(t0)
        axis = cross(start, target)
        angle = math.atan2(math.sqrt(dot(axis, axis)), dot(start, target))
        if angle < 1e-12:
            self.rotate(t0, [0.0, 0.0, 0.0], seconds)
            return
        if dot(axis, axis) < 1e-24:  # half a turn: any axis across the start
            other = [1.0, 0.0, 0.0] if abs(start[0]) < 0.9 else [0.0, 1.0, 0.0]
            axis = cross(start, other)
        axis = normalized(axis)
        self.rotate(t0, [-angle / seconds * a for a in axis], seconds)


class Gyro:
    """The gyro's true imperfections and its output in counts."""

    def __init__(self, truth, seed):
        self.bias = [float(v) for v in truth["bias"]]
        self.gain = [[float(v) for v in row] for row in truth["gain"]]
        self.temp_coef = [float(v) for v in truth["bias_temp_coef"]]
        self.noise_density = float(truth["noise_density"])
        self.rng = random.Random(seed ^ 0x6A71)

    def reading(self, omega, temp_c):
        """W (rad/s) for true angular velocity omega at temp_c, noise-free."""
        dt = temp_c - REFERENCE_C
        return [sum(self.gain[i][j] * omega[j] for j in range(3)) + self.bias[i]
                + self.temp_coef[i] * dt for i in range(3)]

    def counts(self, omega, temp_c, scale, bandwidth_hz, rails=False):
        """scale: in_anglvel_scale (rad/s per count)."""
        w = self.reading(omega, temp_c)
        if rails:
            return [32767 if x >= 0 else -32768 for x in w]
        sigma = self.noise_density * math.sqrt(bandwidth_hz) / scale
        return [max(-32768, min(32767, round(x / scale + self.rng.gauss(0.0, sigma)))) for x in w]
