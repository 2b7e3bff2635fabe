# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro on the readings socket (issue 24), end to end: accelcald on the
emulated MPU6050 with a stored gyro bias; clients that ask ("gyro": true)
get gx, gy, gz in rad/s, bias removed, in the same ACCEL record (JSON and
binary); clients that do not ask get the records they always got."""

import json
import os
import struct
import sys
import tempfile

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "emulator"))
from daemon_process import PATIENCE, running_accelcald  # noqa: E402
from emu_client import EmuClient  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from readings_socket import Readings  # noqa: E402

SCALE = 0.001064724  # in_anglvel_scale, rad/s per count


def calibration_with_gyro_bias(bias):
    """Identity S, zero O and the emulator's true gyro bias, format /2."""
    return ("[calibration]\nformat = accelcal-calibration/2\nid = 0123456789abcdef\n"
            "device = mpu6050\ncreated = 2026-12-23T10:00:00.000000Z\nmethod = test\n"
            "scale = %r\ngravity = 9.80665\nS.row0 = 1 0 0\nS.row1 = 0 1 0\nS.row2 = 0 0 1\n"
            "O = 0 0 0\n\n[gyro]\nbias = %r %r %r\nbias_stderr = 1e-05 1e-05 1e-05\n"
            "poses = 9\n" % ((EmuClient.truth()["scale"],) + tuple(bias)))


@pytest.fixture(scope="module")
def daemon():
    with tempfile.TemporaryDirectory(prefix="accelcal-stream-gyro.") as tmp:
        path = os.path.join(tmp, "readings.sock")
        store = os.path.join(tmp, "calibration.conf")
        with open(store, "w") as f:
            f.write(calibration_with_gyro_bias(EmuClient.truth()["gyro"]["bias"]))
        with running_accelcald(tmp, ["--socket", path, "--rate", "50", "--calibration", store,
                                     "--log-level", "debug", "--idle-timeout", "0"]):
            yield path


@pytest.fixture
def emu():
    with EmuClient() as e:
        e.orient(0, 0, 1)
        e.still()
        yield e
        e.still()


def mean(values):
    return sum(values) / len(values)


def test_hello_says_the_gyro_is_there_and_the_minor_version(daemon):
    r = Readings(daemon)
    try:
        assert r.hello["proto"] == 1 and r.hello["proto_minor"] == 3
        assert r.hello["gyroscope"] is True and r.hello["gyro"] is False
        assert r.hello["calibrated"] is True
    finally:
        r.close()


def test_clients_that_do_not_ask_get_no_gyro(daemon, emu):
    r = Readings(daemon)
    try:
        for _ in range(20):
            accel = r.line_of("ACCEL")
            assert set(accel) == {"class", "seq", "t_ns", "x", "y", "z"}
    finally:
        r.close()


def test_json_clients_get_the_gyro_bias_removed_in_the_same_record(daemon, emu):
    truth = EmuClient.truth()["gyro"]
    r = Readings(daemon)
    try:
        r.send({"cmd": "watch", "gyro": True, "raw": True})
        assert r.line_of("WATCH")["gyro"] is True
        rest = [r.line_of("ACCEL") for _ in range(60)][10:]
        for axis in ("gx", "gy", "gz"):
            # At rest, the stored bias removed: within half a count of zero.
            assert abs(mean([a[axis] for a in rest])) < 0.5 * SCALE, axis
        assert all(set(a) >= {"x", "raw_x", "counts", "gx"} for a in rest)
        # A spin: the served rate is the gyro's gain times it (bias gone).
        emu.rotate(0, 0, 0.5, 30)
        spin = [r.line_of("ACCEL") for _ in range(80)][20:]
        want = [truth["gain"][i][2] * 0.5 for i in range(3)]
        for axis, w in zip(("gx", "gy", "gz"), want):
            assert mean([a[axis] for a in spin]) == pytest.approx(w, abs=0.5 * SCALE), axis
    finally:
        r.close()


def test_binary_clients_get_the_gyro_after_the_acceleration(daemon, emu):
    r = Readings(daemon)
    try:
        r.send({"cmd": "watch", "gyro": True, "temp": True, "format": "binary"})
        assert r.line_of("WATCH")["format"] == "binary"
        rates = []
        while len(rates) < 40:
            header = r.file.read(8)
            assert header[:2] == b"AC"
            kind, length = header[3], struct.unpack_from("<H", header, 4)[0]
            body = r.file.read(length - 8)
            if kind == 3:  # a control message
                continue
            assert (kind, length) == (8, 52)  # ACCEL_TEMP_GYRO
            seq, t_ns, x, y, z, temp, gx, gy, gz = struct.unpack("<Qq3ff3f", body)
            assert z == pytest.approx(9.8, abs=1.0) and 20 < temp < 30  # S = I, O = 0
            rates.append((gx, gy, gz))
        for axis in range(3):
            assert abs(mean([w[axis] for w in rates[10:]])) < 0.6 * SCALE
    finally:
        r.close()
