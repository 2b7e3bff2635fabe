# SPDX-License-Identifier: LGPL-2.1-or-later
"""End to end: the real accelcald on the emulated MPU6050 (real libiio, run
under tests/emulator/emulated-mpu6050 --rate 1000) on a private dbus-daemon,
read by 64 real socket clients."""
import json
import math
import os
import socket
import struct
import tempfile
import time

import sys

import pytest

from daemon_process import running_accelcald
from stream_clients import connect_many, read_in_order

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "support"))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "emulator"))
from emu_client import EmuClient  # noqa: E402

# Bounds waits so that a broken daemon fails rather than hangs.
PATIENCE = 60


@pytest.fixture(scope="module")
def daemon():
    with tempfile.TemporaryDirectory(prefix="accelcal-stream-e2e.") as tmp:
        path = os.path.join(tmp, "run", "readings.sock")
        with running_accelcald(tmp, ["--socket", path, "--rate", "1000", "--calibration",
                                     os.path.join(tmp, "calibration.conf"),
                                     "--log-level", "debug"]):
            yield path


def hello_of(path):
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.settimeout(PATIENCE)
    sock.connect(path)
    return sock, json.loads(sock.makefile("rb").readline())


def test_hello_describes_the_emulated_sensor(daemon):
    sock, hello = hello_of(daemon)
    sock.close()
    assert hello["class"] == "HELLO" and hello["proto"] == 1
    assert hello["device"] == "mpu6050"
    assert hello["rate_hz"] == 1000
    assert hello["units"] == "m/s^2"
    assert hello["calibrated"] is False


def test_sixty_four_clients_get_every_reading_in_order(daemon):
    def still_board(line):
        reading = json.loads(line)
        magnitude = math.sqrt(reading["x"] ** 2 + reading["y"] ** 2 + reading["z"] ** 2)
        assert 9.0 < magnitude < 10.6, reading  # uncalibrated, at rest

    socks = connect_many(daemon, 64)
    read_in_order(socks, 3000, on_first=still_board)  # three seconds at 1 kHz
    for sock in socks:
        sock.close()


def test_raw_binary_and_decimation_through_the_daemon(daemon):
    sock, _ = hello_of(daemon)
    stream = sock.makefile("rb")
    sock.sendall(b'{"cmd":"watch","rate_hz":100,"raw":true,"format":"binary"}\n')
    while True:
        message = json.loads(stream.readline())
        if message["class"] == "WATCH":
            break
    assert message["decimation"] == 10 and message["format"] == "binary"
    seqs = []
    while len(seqs) < 20:
        header = stream.read(8)
        magic, version, kind, length, _ = struct.unpack("<2sBBHH", header)
        assert magic == b"AC" and version == 1
        body = stream.read(length - 8)
        if kind != 2:
            continue
        fields = struct.unpack("<Qq3f3f3hH", body)
        seqs.append(fields[0])
        raw, counts = fields[5:8], fields[8:11]
        # raw = counts x in_accel_scale, the same scale for every axis
        scales = [r / c for r, c in zip(raw, counts) if abs(c) > 1000]
        assert scales and all(abs(s - scales[0]) < 1e-6 for s in scales)
    assert all(b - a == 10 for a, b in zip(seqs, seqs[1:])), seqs
    sock.close()


def until_class(stream, cls):
    while True:
        message = json.loads(stream.readline())
        if message["class"] == cls:
            return message


def watermark_becomes(emu, value, seconds):
    deadline = time.monotonic() + seconds
    while emu.status()["watermark"] != value:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def test_a_two_ms_client_gets_small_refills_and_the_others_keep_their_stream(daemon):
    with EmuClient() as emu:
        other, hello = hello_of(daemon)
        assert hello["latency_ms"] == 40
        other_stream = other.makefile("rb")
        # The default: refills (and the kernel watermark) of 40 ms at 1 kHz.
        assert watermark_becomes(emu, 40, PATIENCE)

        fast, _ = hello_of(daemon)
        fast_stream = fast.makefile("rb")
        fast.sendall(b'{"cmd":"watch","latency_ms":2}\n')
        assert until_class(fast_stream, "WATCH")["latency_ms"] == 2
        assert watermark_becomes(emu, 2, 10)
        # The buffer was re-created under the other client: its stream
        # goes on, in order, with the gap of a re-creation at most.
        previous = None
        for _ in range(500):
            reading = json.loads(other_stream.readline())
            if reading["class"] != "ACCEL":
                continue
            if previous:
                assert reading["seq"] == previous["seq"] + 1
                assert reading["t_ns"] - previous["t_ns"] < 500e6
            previous = reading

        # Gone: the default again, but not at once (no re-creation per
        # connection), within the hysteresis and a refill.
        fast.close()
        time.sleep(0.5)
        assert emu.status()["watermark"] == 2
        assert watermark_becomes(emu, 40, 10)
        other.close()


def watch(sock, stream, command):
    sock.sendall(json.dumps(dict(command, cmd="watch")).encode() + b"\n")
    while True:
        message = json.loads(stream.readline())
        if message["class"] == "WATCH":
            return message


def binary_records(stream, kind, count):
    out = []
    while len(out) < count:
        magic, version, got, length, _ = struct.unpack("<2sBBHH", stream.read(8))
        assert magic == b"AC" and version == 1
        body = stream.read(length - 8)
        if got == kind:
            out.append((length, body))
    return out


def test_temperature_in_json_and_binary_records(daemon):
    """temp_c is the emulated die's temperature, from the same scan as x/y/z,
    only for a client that asks; HELLO says the device has it."""
    with EmuClient() as emu:
        emu.temperature("set", 31.5)
        try:
            sock, hello = hello_of(daemon)
            assert hello["proto_minor"] >= 2
            assert hello["temperature"] is True and hello["temp"] is False
            stream = sock.makefile("rb")
            assert watch(sock, stream, {"rate_hz": 100})["temp"] is False
            plain = json.loads(stream.readline())
            assert plain["class"] == "ACCEL" and "temp_c" not in plain
            assert watch(sock, stream, {"temp": True})["temp"] is True
            deadline = time.monotonic() + PATIENCE
            while True:
                reading = json.loads(stream.readline())
                if reading["class"] == "ACCEL" and abs(reading["temp_c"] - 31.5) < 0.05:
                    break
                assert time.monotonic() < deadline, reading
            # Binary: ACCEL_TEMP (4), 40 bytes; with raw, ACCEL_RAW_TEMP (5), 60.
            assert watch(sock, stream, {"format": "binary"})["format"] == "binary"
            for length, body in binary_records(stream, 4, 5):
                fields = struct.unpack("<Qq3ff", body)
                assert length == 40 and abs(fields[5] - 31.5) < 0.05, fields
            sock.sendall(b'{"cmd":"watch","raw":true}\n')
            for length, body in binary_records(stream, 5, 5):
                fields = struct.unpack("<Qq3f3f3hHf", body)
                assert length == 60 and abs(fields[12] - 31.5) < 0.05, fields
            sock.close()
        finally:
            emu.temperature("set", EmuClient.truth()["thermal"]["ambient_c"])
