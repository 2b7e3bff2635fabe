# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro on the readings socket (issue 24), end to end: accelcald on the
emulated MPU6050 with a stored gyro bias; clients that ask ("gyro": true)
get gx, gy, gz in rad/s, bias removed, in the same ACCEL record (JSON and
binary); clients that do not ask get the records they always got.  With
"gyro_raw": true (protocol minor 4) they also get the gyro uncorrected,
graw_x/y/z and gcounts: the served gyro plus the bias D-Bus GyroBias says
the daemon subtracts, and the counts times in_anglvel_scale."""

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
from gyro_bias_bus import EMULATED_ANGLVEL_SCALE, check_gyro_raw, with_one_bias  # noqa: E402
from readings_socket import Readings  # noqa: E402

SCALE = EMULATED_ANGLVEL_SCALE  # in_anglvel_scale, rad/s per count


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
                                     "--log-level", "debug", "--idle-timeout", "0"]) as proc:
            daemon_bus[path] = proc.bus_address
            yield path


daemon_bus = {}  # socket path -> the daemon's bus address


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
        assert r.hello["proto"] == 1 and r.hello["proto_minor"] == 4
        assert r.hello["gyroscope"] is True and r.hello["gyro"] is False
        assert r.hello["gyro_raw"] is False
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


def binary_records(r, count):
    """The next `count` reading records: (type, body after the header)."""
    records = []
    while len(records) < count:
        header = r.file.read(8)
        assert header[:2] == b"AC"
        kind, length = header[3], struct.unpack_from("<H", header, 4)[0]
        body = r.file.read(length - 8)
        if kind != 3:  # not a control message
            records.append((kind, length, body))
    return records


MINOR3_KEYS = ["class", "seq", "t_ns", "x", "y", "z", "raw_x", "raw_y", "raw_z", "counts",
               "temp_c", "gx", "gy", "gz"]


def test_clients_of_minor_3_get_the_records_they_got(daemon, emu):
    """Everything a minor-3 client can ask for, and nothing more: the members
    in their order, and binary type 9 of its 72 bytes (the bytes themselves:
    tests/stream/protocol_test.cpp, against the encoder of minor 3)."""
    r = Readings(daemon)
    try:
        r.send({"cmd": "watch", "gyro": True, "raw": True, "temp": True})
        watch = r.line_of("WATCH")
        assert watch["gyro"] is True and watch["gyro_raw"] is False
        for _ in range(10):
            assert list(r.line_of("ACCEL")) == MINOR3_KEYS
        r.send({"cmd": "watch", "format": "binary"})
        r.line_of("WATCH")
        assert {(kind, length) for kind, length, _ in binary_records(r, 10)} == {(9, 72)}
    finally:
        r.close()


def check_json_gyro_raw(rows, bias):
    for row in rows:
        assert list(row) == ["class", "seq", "t_ns", "x", "y", "z", "gx", "gy", "gz",
                             "graw_x", "graw_y", "graw_z", "gcounts"], row
        # Two values rounded to 1e-6 each.
        check_gyro_raw([row[k] for k in ("gx", "gy", "gz")],
                       [row[k] for k in ("graw_x", "graw_y", "graw_z")], row["gcounts"],
                       bias, 1.01e-6)


def test_json_gyro_raw_is_the_served_gyro_plus_the_bias(daemon, emu):
    r = Readings(daemon)
    try:
        # Alone: it brings gx, gy, gz with it.
        r.send({"cmd": "watch", "gyro_raw": True})
        watch = r.line_of("WATCH")
        assert watch["gyro_raw"] is True and watch["gyro"] is True
        rows, bias = with_one_bias(daemon_bus[daemon], lambda: r.accel(45)[5:])
        # A rest the daemon measured its bias over: the chip's zero-rate output.
        assert any(b != 0 for b in bias), bias
        check_json_gyro_raw(rows, bias)
        # A spin: the uncorrected gyro moves with it, the difference stays the bias.
        emu.rotate(0, 0, 0.5, 30)
        rows, bias = with_one_bias(daemon_bus[daemon], lambda: r.accel(60)[20:])
        assert sum(row["graw_z"] for row in rows) / len(rows) > 0.4
        check_json_gyro_raw(rows, bias)
        # Off again: the records of before, the gyro with it ("gyro" was never asked).
        r.send({"cmd": "watch", "gyro_raw": False})
        watch = r.line_of("WATCH")
        assert watch["gyro_raw"] is False and watch["gyro"] is False
        assert list(r.line_of("ACCEL")) == ["class", "seq", "t_ns", "x", "y", "z"]
    finally:
        r.close()


def test_binary_gyro_raw_after_the_gyro(daemon, emu):
    r = Readings(daemon)
    try:
        r.send({"cmd": "watch", "gyro_raw": True, "raw": True, "temp": True,
                "format": "binary"})
        assert r.line_of("WATCH")["format"] == "binary"
        records, bias = with_one_bias(daemon_bus[daemon], lambda: binary_records(r, 45)[5:])
        for kind, length, body in records:
            assert (kind, length) == (13, 92)  # ACCEL_RAW_TEMP_GYRO_RAW
            values = struct.unpack("<Qq3f3f3hHf3f3f3hH", body)
            temp, gyro, graw, gcounts = values[12], values[13:16], values[16:19], values[19:22]
            assert 20 < temp < 30 and values[22] == 0 and values[11] == 0
            check_gyro_raw(gyro, graw, gcounts, bias, 1e-6)  # float32 of ~0.03 rad/s
        r.send({"cmd": "watch", "raw": False, "temp": False})
        assert {(kind, length) for kind, length, _ in binary_records(r, 20)[5:]} == {(10, 68)}
    finally:
        r.close()


def test_decimation_and_latency_with_gyro_raw(daemon, emu):
    """10 Hz of the 50: every 5th reading; 20 ms of latency: one period."""
    r = Readings(daemon)
    try:
        r.send({"cmd": "watch", "gyro_raw": True, "rate_hz": 10, "latency_ms": 20})
        watch = r.line_of("WATCH")
        assert (watch["decimation"], watch["rate_hz"], watch["latency_ms"]) == (5, 10, 20)
        rows = [r.line_of("ACCEL") for _ in range(12)]
        assert [b["seq"] - a["seq"] for a, b in zip(rows, rows[1:])] == [5] * 11
        assert all(len(row["gcounts"]) == 3 for row in rows)
    finally:
        r.close()


def test_a_gyro_raw_of_a_wrong_type_is_refused(daemon, emu):
    r = Readings(daemon)
    try:
        for value in ("yes", 1, None, [True], {"on": True}):
            r.send({"cmd": "watch", "gyro_raw": value, "gyro": True})
            error = r.line_of("ERROR")
            assert error["code"] == "bad-argument", error
            assert error["message"] == '"gyro_raw" must be true or false', error
        # The whole command ignored: the settings of before, the connection up.
        r.send({"cmd": "hello"})
        hello = r.line_of("HELLO")
        assert hello["gyro_raw"] is False and hello["gyro"] is False
        assert list(r.line_of("ACCEL")) == ["class", "seq", "t_ns", "x", "y", "z"]
    finally:
        r.close()
