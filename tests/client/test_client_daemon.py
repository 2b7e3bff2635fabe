# SPDX-License-Identifier: LGPL-2.1-or-later
"""libaccelcal (through tests/client/client_probe.c) and the Python module
against the real accelcald on the emulated MPU6050 (real libiio, run under
tests/emulator/emulated-mpu6050 --rate 200): negotiation, a daemon restart,
and the readings socket on TCP through systemd-socket-proxyd started as
conf/accelcal-tcp.socket and conf/accelcal-tcp.service start it."""
import asyncio
import math
import os
import shlex
import socket
import subprocess
import sys
import time

import accelcal

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "emulator"))
from emu_client import EmuClient  # noqa: E402
from gyro_bias_bus import check_gyro_raw, with_one_bias  # noqa: E402

PROBE = os.environ["CLIENT_PROBE"]
CONF = os.path.join(os.environ["ACCELCAL_SOURCE_ROOT"], "conf")


def probe(address, *args, count=100):
    result = subprocess.run([PROBE, str(count), *args], capture_output=True, text=True,
                            timeout=120, env=dict(os.environ, ACCELCAL_SOCKET=address))
    assert result.returncode == 0, result.stderr
    hello, *rows, latency = result.stdout.splitlines()
    assert latency.startswith("latency ")
    probe.latency_ms = int(latency.split()[1])
    return hello.split(), [row.split() for row in rows]


def at_rest(x, y, z):
    return 9.0 < math.sqrt(x * x + y * y + z * z) < 10.6  # uncalibrated, at rest


def check_probe_rows(rows, count, step=1, raw=False):
    assert len(rows) == count
    seqs = [int(row[0]) for row in rows]
    assert all(b - a == step for a, b in zip(seqs, seqs[1:])), seqs
    for row in rows:
        x, y, z = map(float, row[2:5])
        assert at_rest(x, y, z), row
        raw_values = [float(v) for v in row[5:8]]
        if raw:
            assert all(abs(r - c) < 1e-5 for r, c in zip(raw_values, (x, y, z))), row
        else:
            assert all(math.isnan(v) for v in raw_values), row


def test_c_library_hello_and_readings(daemon):
    hello, rows = probe(daemon.path, count=100)
    # The emulated MPU6050 has its die temperature channel (HELLO "temperature").
    # And its gyro (HELLO "gyroscope").
    assert hello == ["hello", "1", "4", "realtime", "mpu6050", "0", "1", "1"]
    check_probe_rows(rows, 100)
    assert int(rows[0][8]) & 4  # ACCELCAL_READING_CONNECTED
    # t_ns is on CLOCK_REALTIME, as HELLO says: within a minute of now.
    assert abs(int(rows[-1][1]) - time.time_ns()) < 60e9


def test_c_library_rate_raw_and_binary(daemon):
    _, rows = probe(daemon.path, "rate=50", "raw", "binary", "temp", "latency=100", count=20)
    check_probe_rows(rows, 20, step=4, raw=True)
    assert probe.latency_ms == 40  # more than the default is granted the default
    # The emulated die's temperature, flagged (ACCELCAL_READING_TEMPERATURE).
    ambient = EmuClient.truth()["thermal"]["ambient_c"]
    for row in rows:
        assert int(row[8]) & 2 and abs(float(row[11]) - ambient) < 0.05, row
    _, rows = probe(daemon.path, count=5)
    assert all(math.isnan(float(row[11])) and not int(row[8]) & 2 for row in rows)
    _, rows = probe(daemon.path, "latency=10", count=20)
    check_probe_rows(rows, 20)
    assert probe.latency_ms == 10


def test_c_library_gyro_in_json_and_binary(daemon):
    """Issue 24: the gyro asked for comes with every reading, in rad/s, the
    emulated board at rest (its true rate 0): what the chip reads is its
    bias, well inside the MPU6050's +-20 deg/s zero-rate output."""
    for args in ((), ("binary", "raw", "temp")):
        _, rows = probe(daemon.path, "gyro", *args, count=20)
        check_probe_rows(rows, 20, raw="raw" in args)
        for row in rows:
            assert int(row[8]) & 16, row  # ACCELCAL_READING_GYRO
            gyro = [float(v) for v in row[12:15]]
            assert all(abs(g) < math.radians(20) for g in gyro), row
    _, rows = probe(daemon.path, count=5)
    assert all(not int(row[8]) & 16 and all(math.isnan(float(v)) for v in row[12:15])
               for row in rows)


def test_python_module_gyro(daemon):
    for binary in (False, True):
        with accelcal.Client(daemon.path, gyro=True, binary=binary, timeout=30) as client:
            readings = [client.read() for _ in range(20)]
            assert client.info.has_gyro is True and client.info.gyro is True
        for r in readings:
            assert r.gyro is not None and all(abs(g) < math.radians(20) for g in r.gyro), r
    with accelcal.Client(daemon.path, timeout=30) as client:
        assert client.read().gyro is None
        assert client.info.has_gyro is True and client.info.gyro is False


def test_c_library_gyro_raw_in_json_and_binary(daemon):
    """Protocol minor 4: accelcal_client_set_gyro_raw() gives graw_x/y/z and
    gcounts with ACCELCAL_READING_GYRO_RAW, and the gyro with them."""
    for args in ((), ("binary", "raw", "temp")):
        (_, rows), bias = with_one_bias(
            daemon.address, lambda: probe(daemon.path, "gyro_raw", *args, count=20))
        check_probe_rows(rows, 20, raw="raw" in args)
        for row in rows:
            assert int(row[8]) & 48 == 48, row  # ACCELCAL_READING_GYRO | _GYRO_RAW
            # gx printed to 1e-6, both rounded to 1e-6 on the wire (or float32).
            check_gyro_raw([float(v) for v in row[12:15]], [float(v) for v in row[15:18]],
                           [int(v) for v in row[18:21]], bias, 2.1e-6)
    _, rows = probe(daemon.path, "gyro", count=5)
    assert all(not int(row[8]) & 32 and all(math.isnan(float(v)) for v in row[15:18])
               and row[18:21] == ["0", "0", "0"] for row in rows)


def test_python_module_gyro_raw(daemon):
    for binary in (False, True):
        def take():
            with accelcal.Client(daemon.path, gyro_raw=True, binary=binary,
                                 timeout=30) as client:
                readings = [client.read() for _ in range(20)]
                assert client.info.gyro_raw is True and client.info.gyro is True
                return readings
        readings, bias = with_one_bias(daemon.address, take)
        for r in readings:
            assert r.gyro is not None and r.gyro_raw is not None, r
            check_gyro_raw(r.gyro, r.gyro_raw, r.gcounts, bias, 1.01e-6)


def test_python_module_against_the_daemon(daemon):
    with accelcal.Client(daemon.path, rate_hz=100, raw=True, timeout=30) as client:
        readings = [client.read() for _ in range(20)]
        assert client.info.device == "mpu6050" and client.info.rate_hz == 200
        assert client.info.clock == "realtime" and client.info.proto_minor == 4
        assert client.info.decimation == 2
        assert client.info.has_temperature is True and client.info.temperature is False
        assert client.info.latency_ms == 40  # the daemon's default
    assert all(b.seq - a.seq == 2 for a, b in zip(readings, readings[1:]))
    # Less than a sample period is granted as one period (5 ms at 200 Hz).
    with accelcal.Client(daemon.path, latency_ms=2, timeout=30) as client:
        client.read()
        assert client.info.latency_ms == 5
    for r in readings:
        assert at_rest(r.x, r.y, r.z) and r.raw is not None and r.counts is not None

    assert all(r.temp_c is None for r in readings)

    async def main():
        async with accelcal.AsyncClient(daemon.path, binary=True, temperature=True) as client:
            readings = [await client.read() for _ in range(50)]
            assert client.info.temperature is True
            return readings

    readings = asyncio.run(asyncio.wait_for(main(), 30))
    assert all(b.seq - a.seq == 1 for a, b in zip(readings, readings[1:]))
    ambient = EmuClient.truth()["thermal"]["ambient_c"]
    assert all(abs(r.temp_c - ambient) < 0.05 for r in readings), readings[:3]


def test_both_libraries_reconnect_when_the_daemon_restarts(daemon):
    proc = subprocess.Popen([PROBE, "100000"], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ, ACCELCAL_SOCKET=daemon.path))
    client = accelcal.Client(daemon.path, timeout=30).connect(30)
    try:
        assert proc.stdout.readline().startswith("hello ")
        for _ in range(20):
            assert len(proc.stdout.readline().split()) == 21
        assert client.read() is not None
        daemon.stop()
        daemon.start()
        # The C client: a reading flagged CONNECTED, on its second connection.
        deadline = time.monotonic() + 60
        while True:
            assert time.monotonic() < deadline
            row = proc.stdout.readline().split()
            assert len(row) == 21, row
            if int(row[8]) & 4:
                break
        assert row[10] == "2"
        # The Python one.
        while True:
            r = client.read()
            assert r is not None and time.monotonic() < deadline
            if r.connected:
                break
        assert client.info.connections == 2
    finally:
        proc.kill()
        proc.wait()
        client.close()


def unit_value(path, key):
    """The value of `key=` in a unit file (continuation lines joined)."""
    with open(path) as unit:
        text = unit.read().replace("\\\n", " ")
    values = [line.split("=", 1)[1].strip() for line in text.splitlines()
              if line.startswith(key + "=")]
    assert values, f"no {key}= in {path}"
    return values[-1]


def test_tcp_through_the_socket_proxy(daemon):
    # systemd-socket-proxyd exactly as accelcal-tcp.service runs it, on a TCP
    # socket passed the way accelcal-tcp.socket passes it (LISTEN_FDS=1, fd 3).
    command = shlex.split(unit_value(os.path.join(CONF, "accelcal-tcp.service"), "ExecStart"))
    assert command[-1] == accelcal.DEFAULT_SOCKET
    command[-1] = daemon.path
    assert unit_value(os.path.join(CONF, "accelcal-tcp.socket"), "ListenStream")
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.bind(("127.0.0.1", 0))
    listener.listen(16)
    port = listener.getsockname()[1]
    proxy = subprocess.Popen(["/bin/sh", "-c", 'LISTEN_PID=$$ exec "$@"', "sh"] + command,
                             env=dict(os.environ, LISTEN_FDS="1"), pass_fds=(3,),
                             preexec_fn=lambda: os.dup2(listener.fileno(), 3))
    try:
        address = f"tcp:127.0.0.1:{port}"
        hello, rows = probe(address, "binary", count=50)
        assert hello[:5] == ["hello", "1", "4", "realtime", "mpu6050"]
        check_probe_rows(rows, 50)
        with accelcal.Client(address, rate_hz=20, timeout=30) as client:
            readings = [client.read() for _ in range(5)]
        assert all(b.seq - a.seq == 10 for a, b in zip(readings, readings[1:]))
    finally:
        proxy.terminate()
        proxy.wait(timeout=10)
        listener.close()
