# SPDX-License-Identifier: LGPL-2.1-or-later
"""Simulated MPU6050 captures (accelcal-capture/1) for the offline-fit tests.

A true sensitivity S and offset O within the datasheet, white noise at the
datasheet's density, int16 counts:  V = S^-1 A + O,  counts = round(V / scale).
"""

import json
import math
import random

SCALE = 0.000598
GRAVITY = 9.7915
S_TRUE = [[1.012, 0.004, -0.006], [0.004, 0.987, 0.003], [-0.006, 0.003, 1.021]]
O_TRUE = [0.21, -0.15, 0.33]
NOISE_COUNTS = 4.0


def _inverse(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return [[(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def _unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def design(count=9):
    faces = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    tilts = [[1, 1, 0], [0, 1, 1], [1, 0, 1]]
    if count == 18:
        tilts = [[a, b, 0] for a in (1, -1) for b in (1, -1)] + \
                [[0, a, b] for a in (1, -1) for b in (1, -1)] + \
                [[a, 0, b] for a in (1, -1) for b in (1, -1)]
    return [_unit(d) for d in faces + tilts]


def capture(count=9, samples=300, seed=3, moving_pose=None):
    rng = random.Random(seed)
    inverse = _inverse(S_TRUE)
    poses = []
    for k, direction in enumerate(design(count)):
        a = [GRAVITY * x for x in direction]
        v = [sum(inverse[i][j] * a[j] for j in range(3)) + O_TRUE[i] for i in range(3)]
        rows = []
        for n in range(samples):
            wobble = 0.0
            if moving_pose == k + 1:
                wobble = 2.5 * math.sin(2 * math.pi * 1.3 * n / 50.0) / SCALE
            rows.append([max(-32768, min(32767, round(v[i] / SCALE + rng.gauss(0, NOISE_COUNTS) +
                                                      wobble * (i == 0))))
                         for i in range(3)])
        poses.append({"label": "pose %d" % (k + 1), "samples": rows})
    return {"format": "accelcal-capture/1", "scale": SCALE, "g": GRAVITY, "rate_hz": 50,
            "device": "mpu6050", "poses": poses}


def write(path, **kwargs):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(capture(**kwargs), f)
    return path
