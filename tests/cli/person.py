# SPDX-License-Identifier: LGPL-2.1-or-later
"""A person holding the emulated MPU6050, following calib-wizard's screen.

calib-wizard prints, for every pose, a heading such as

    Pose 3 of 9: +Y up
      Target: +Y up; gravity along (+0.000, +1.000, +0.000)

and the person reads that, picks the board up (it shakes while it moves),
puts it down in that orientation, a little off as a hand does, and keeps it
still.  Nothing here talks to the daemon: only the screen and the board.
"""

import math
import os
import random
import re
import sys
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "emulator"))

from emu_client import EmuClient  # noqa: E402

POSE_RE = re.compile(r"Pose (\d+) of (\d+): (.*)")
TARGET_RE = re.compile(r"along \(([-+0-9.]+), ([-+0-9.]+), ([-+0-9.]+)\)")
REJECTED_RE = re.compile(r"Pose (\d+) rejected: (.*)")


def parse_request(text):
    """The last pose the screen asks for: (pose, count, label, direction) or None."""
    found = None
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = POSE_RE.search(line)
        if not m:
            continue
        for follow in lines[i + 1:i + 3]:
            t = TARGET_RE.search(follow)
            if t:
                found = (int(m.group(1)), int(m.group(2)), m.group(3).strip(),
                         tuple(float(v) for v in t.groups()))
                break
    return found


def normalise(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


def perturb(direction, degrees, rng):
    """The direction tipped by `degrees` about a random axis: a hand's placement."""
    d = normalise(direction)
    # Any vector not parallel to d gives a perpendicular one.
    helper = (1.0, 0.0, 0.0) if abs(d[0]) < 0.9 else (0.0, 1.0, 0.0)
    u = normalise((d[1] * helper[2] - d[2] * helper[1],
                   d[2] * helper[0] - d[0] * helper[2],
                   d[0] * helper[1] - d[1] * helper[0]))
    w = (d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0])
    phi = rng.uniform(0, 2 * math.pi)
    a = math.radians(degrees)
    return normalise(tuple(math.cos(a) * d[k] + math.sin(a) * (math.cos(phi) * u[k] +
                                                              math.sin(phi) * w[k])
                           for k in range(3)))


def wrong_direction(direction):
    """Where a confused person puts the board: turned a quarter over (another face)."""
    x, y, z = normalise(direction)
    return normalise((z, x, y))


class Person:
    def __init__(self, emu=None, seed=1, placement_deg=1.0, log=None):
        self.emu = emu or EmuClient()
        self.rng = random.Random(seed)
        self.placement_deg = placement_deg
        self.log = log or (lambda text: print(text, flush=True))

    def _move_to(self, direction, what):
        # Picking the board up and turning it: it shakes on the way.
        self.emu.shake(2.0)
        time.sleep(0.4)
        self.emu.orient(*direction)
        time.sleep(0.3)
        self.emu.still()
        self.log("[person] %s" % what)

    def hold(self, direction, label=""):
        placed = perturb(direction, self.rng.uniform(0.2, self.placement_deg), self.rng)
        self._move_to(placed, "turns the board: %s, and keeps it still" % (label or str(direction)))

    def hold_wrong(self, direction, label=""):
        wrong = wrong_direction(direction)
        self._move_to(wrong, "puts the board down the wrong way (asked for %s, holds "
                             "(%+.2f, %+.2f, %+.2f))" % (label or str(direction), *wrong))

    def fidget(self):
        self.emu.shake(3.0)
        self.log("[person] fidgets with the board while it is being captured")

    def calm(self):
        self.emu.still()
