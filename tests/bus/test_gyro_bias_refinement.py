# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro's bias refined in use (issue 24, item 3), end to end: the real
accelcald on the emulated MPU6050, its store holding a gyro bias that is off
(as one from a colder day is); the board rests as it would in use, and
Sensor.GyroBiasEstimate converges to the emulator's true bias, which the
daemon then subtracts (GyroBias, GyroBiasSource "estimate", the socket's
gx/gy/gz), in memory only: the store is never written.  A spin about the
vertical, which no accelerometer sees, and shaking do not move the estimate;
refine-gyro-bias = false puts the calibration's bias back."""

import math
import os
import time

import pytest

from accelcal_bus import Client, hold, reload_config, served_gyro, wait_until
from daemon_fixtures import running_daemon, seed_store
from emu_client import EmuClient

SCALE = 0.001064724  # in_anglvel_scale, rad/s per count
REST = 3.5  # s: a rest counts from 2 s (as in test_drift.py)
# The store's bias is off by this (0.57 deg/s) on every axis.
STALE = 0.01


def stored_bias():
    return [b + STALE for b in EmuClient.truth()["gyro"]["bias"]]


def calibration_text():
    """Identity S, zero O and a stale gyro bias, format /2."""
    return ("[calibration]\nformat = accelcal-calibration/2\nid = 0123456789abcdef\n"
            "device = mpu6050\ncreated = 2026-12-23T10:00:00.000000Z\nmethod = test\n"
            "scale = %r\ngravity = 9.80665\nS.row0 = 1 0 0\nS.row1 = 0 1 0\nS.row2 = 0 0 1\n"
            "O = 0 0 0\n\n[gyro]\nbias = %r %r %r\nbias_stderr = 1e-05 1e-05 1e-05\n"
            "poses = 9\n" % ((EmuClient.truth()["scale"],) + tuple(stored_bias())))


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    seed_store(workdir, calibration_text())
    with running_daemon(bus, workdir) as d:
        yield d


def rest(emu, direction, seconds=REST):
    """The board is put down in `direction` and left there."""
    hold(emu, direction)
    time.sleep(seconds)


def start_afresh(emu, client=None):
    """Picked up: the rest since the daemon started ends (it counts when it
    lasted 2 s); returns the rests seen so far."""
    emu.shake(3.0)
    time.sleep(1.5)
    emu.still()
    return client.sensor_property("GyroBiasEstimateRests") if client else 0


def gyro_rests(daemon):
    return [line for line in daemon.log_text().splitlines() if "Gyro rest of" in line]


FACES = ([1, 0, 0], [0, 1, 0], [0, 0, -1], [-1, 0, 0], [0, 0, 1])


def test_without_a_stored_bias_the_estimate_is_the_only_one(bus, workdir, emu):
    """An uncalibrated board (as ArduPilot's at every boot): no bias until
    three rests agree, then the estimate."""
    own = os.path.join(workdir, "uncalibrated")
    os.makedirs(own, exist_ok=True)
    truth = EmuClient.truth()["gyro"]["bias"]
    with running_daemon(bus, own) as d:
        c = Client(bus.address)
        try:
            assert c.sensor_property("Calibrated") is False
            assert c.sensor_property("GyroBiasSource") == "none"
            assert c.sensor_property("GyroBias") == [0.0, 0.0, 0.0]
            assert all(math.isnan(v) for v in c.sensor_property("GyroBiasEstimate"))
            start_afresh(emu)
            for face in FACES[:3]:
                rest(emu, face)
            hold(emu, FACES[3])
            wait_until(lambda: c.sensor_property("GyroBiasSource") == "estimate", "the estimate")
            assert c.sensor_property("GyroBias") == pytest.approx(truth, abs=0.2 * SCALE)
            served = served_gyro(d)
            for axis in range(3):
                assert abs(served[axis]) < 0.5 * SCALE, served
        finally:
            c.close()


def test_natural_rests_refine_the_gyro_bias_and_motion_does_not_pollute_it(client, emu, daemon):
    truth = EmuClient.truth()["gyro"]["bias"]
    with open(daemon.calibration, "rb") as f:
        stored_file = f.read()
    # The calibration's bias until the rests say otherwise.
    assert client.sensor_property("GyroBiasSource") == "calibration"
    assert client.sensor_property("GyroBias") == pytest.approx(stored_bias(), abs=1e-12)
    served = served_gyro(daemon)
    for axis in range(3):
        assert served[axis] == pytest.approx(-STALE, abs=0.5 * SCALE), served

    # Two rests: measured, not yet enough evidence to subtract.
    seen = start_afresh(emu, client)
    for face in FACES[:2 - seen]:
        rest(emu, face)
    hold(emu, FACES[2])  # the move ends the second rest
    wait_until(lambda: client.sensor_property("GyroBiasEstimateRests") == 2, "two rests")
    assert client.sensor_property("GyroBiasSource") == "calibration"
    estimate = client.sensor_property("GyroBiasEstimate")
    assert estimate == pytest.approx(truth, abs=0.2 * SCALE), (estimate, truth)

    # The third: settled, and subtracted from then on.
    time.sleep(REST)
    hold(emu, FACES[3])
    wait_until(lambda: client.sensor_property("GyroBiasSource") == "estimate", "the estimate")
    assert client.sensor_property("GyroBiasEstimateRests") == 3
    bias = client.sensor_property("GyroBias")
    errors = [b - t for b, t in zip(bias, truth)]
    print("gyro bias after 3 rests: %s rad/s, error %s rad/s (%s counts)"
          % (bias, errors, [e / SCALE for e in errors]))
    assert bias == pytest.approx(truth, abs=0.2 * SCALE)
    assert bias == client.sensor_property("GyroBiasEstimate")
    served = served_gyro(daemon)
    print("served gyro at rest with the estimate subtracted: %s rad/s" % served)
    for axis in range(3):
        assert abs(served[axis]) < 0.5 * SCALE, served
    assert "Gyro bias from 3 natural rests" in daemon.log_text()

    # A spin about the vertical (6 deg/s): the accelerometer stays still, so
    # only the gyro can tell.  The rest in progress ends where it starts;
    # the spin, steady, is a "rest" of its own that the others outvote.
    time.sleep(REST)
    rests_before_spin = len(gyro_rests(daemon))
    emu.rotate(0.1, 0, 0, 6.0)  # about x: the board faces -x (FACES[3])
    wait_until(lambda: len(gyro_rests(daemon)) > rests_before_spin, "the rest before the spin")
    wait_until(lambda: client.sensor_property("GyroBiasEstimateRests") == 4, "four rests")
    before = client.sensor_property("GyroBiasEstimate")
    applied = client.sensor_property("GyroBias")
    wait_until(lambda: len(gyro_rests(daemon)) > rests_before_spin + 1, "the spin's end",
               timeout=20)
    spin = gyro_rests(daemon)[-1]
    print("the spin, as a rest: " + spin)
    assert "4 of the last 5 rests agree" in spin, spin
    assert client.sensor_property("GyroBiasEstimate") == before
    assert client.sensor_property("GyroBias") == applied
    assert client.sensor_property("GyroBiasEstimateRests") == 4

    # Shaken: no rest at all, the estimate as it was.
    emu.shake(3.0)
    time.sleep(REST)
    emu.still()
    time.sleep(0.5)
    assert client.sensor_property("GyroBiasEstimate") == before
    assert len(gyro_rests(daemon)) == rests_before_spin + 2

    # refine-gyro-bias = false: the calibration's bias again, the estimate
    # still reported; true: the estimate again.
    reload_config(daemon, "[accelcald]\nrefine-gyro-bias = false\n")
    wait_until(lambda: client.sensor_property("GyroBiasSource") == "calibration", "calibration")
    assert client.sensor_property("GyroBias") == pytest.approx(stored_bias(), abs=1e-12)
    assert client.sensor_property("GyroBiasEstimate") == before
    reload_config(daemon, "[accelcald]\nrefine-gyro-bias = true\n")
    wait_until(lambda: client.sensor_property("GyroBiasSource") == "estimate", "the estimate")
    assert client.sensor_property("GyroBias") == applied

    # In memory only: the store is as it was, byte for byte.
    with open(daemon.calibration, "rb") as f:
        assert f.read() == stored_file
    assert client.sensor_property("CalibrationId") == "0123456789abcdef"
