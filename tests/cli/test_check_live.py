# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard check, live: accelcald on the emulated MPU6050, over a private bus.

Runs under tests/emulator/emulated-mpu6050.  After a calibration (the person
simulator plays the run), the person turns the board through random
orientations while `check` scores each still period from the readings socket.
"""

import json
import math
import os
import random
import subprocess
import sys
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from person import Person, normalise  # noqa: E402


@pytest.fixture(scope="module")
def calibrated():
    with harness.daemon_on_private_bus() as (bus, daemon, truth, _):
        harness.calibrate(bus, truth, daemon=daemon)
        yield bus, daemon, truth


def angle_deg(a, b):
    a, b = normalise(a), normalise(b)
    return math.degrees(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(a, b))))))


def random_directions(count, seed):
    rng = random.Random(seed)
    return [normalise([rng.gauss(0, 1) for _ in range(3)]) for _ in range(count)]


def live_check(bus, directions, *args):
    """Starts check, lets the board rest where it is, then plays the person."""
    person = Person(seed=5, log=lambda text: None)
    check = subprocess.Popen([harness.WIZARD, "--bus", bus.address, "check", "--seconds", "1.5",
                              "--count", str(len(directions) + 1), *args],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # the first orientation: where the board lies
    for direction in directions:
        person.hold(direction)
        time.sleep(3.0)
    out, err = check.communicate(timeout=60)
    return check.returncode, out, err


def test_live_check_scores_each_orientation_the_person_holds(calibrated):
    bus, daemon, truth = calibrated
    harness.emuctl("orient", 0, 0, 1)
    harness.emuctl("still")
    directions = random_directions(4, seed=13)
    code, out, err = live_check(bus, directions, "--json")
    assert code == 0, out + err + daemon.read_log()
    report = json.loads(out)
    assert report["count"] == 5 and report["passed"]
    assert report["g"] == pytest.approx(truth["gravity"])
    # Calibrated on the same emulated sensor: well inside a milli-g or two.
    assert 0 < report["rms_mg"] <= report["worst_mg"] < 3.0, report
    print("live check: %d orientations, %.3f mg RMS, worst %.3f mg" % (
        report["count"], report["rms_mg"], report["worst_mg"]))
    # Each scored orientation is where the person put the board (placed
    # within a degree, and the calibrated frame is the sensor's up to a
    # small rotation).
    scored = report["orientations"]
    assert angle_deg(scored[0]["a"], (0, 0, 1)) < 3
    for orientation, direction in zip(scored[1:], directions):
        assert angle_deg(orientation["a"], direction) < 3, (orientation, direction)
        assert orientation["samples"] >= 1.5 * 50 * 0.9


def test_live_check_with_max_mg_exits_1_and_says_so(calibrated):
    bus, daemon, _ = calibrated
    code, out, err = live_check(bus, random_directions(2, seed=17), "--max-mg", "0.0001")
    assert code == 1, out + err
    assert "FAIL: worst" in out
    # One line per orientation as it happens, then the summary.
    assert out.count("|a| - g =") == 3, out
    assert "3 orientations:" in out
