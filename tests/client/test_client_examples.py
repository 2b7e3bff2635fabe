# SPDX-License-Identifier: LGPL-2.1-or-later
"""The examples of docs/examples and the Python module accelcal against a
stream-harness process (the daemon's StreamServer with synthetic readings:
reading k has x = (k % 1000) / 1000, z = 9.80665, raw = corrected + 0.5)."""
import asyncio
import os
import subprocess
import sys

import pytest

import accelcal

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples")


def expected_x(seq):
    return (seq % 1000) / 1000


def run(cmd, path):
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, ACCELCAL_SOCKET=path))
    assert result.returncode == 0, result.stderr
    return result.stdout.splitlines()


def check_rows(lines, count, step=1, raw=False):
    rows = [line.split() for line in lines if not line.startswith("#")]
    assert len(rows) == count, lines
    seqs = [int(row[0]) for row in rows]
    assert seqs == list(range(seqs[0], seqs[0] + step * count, step))
    for row in rows:
        assert abs(float(row[2]) - expected_x(int(row[0]))) < 1e-5
        assert abs(float(row[4]) - 9.80665) < 1e-5
        if raw:
            assert abs(float(row[5]) - float(row[2]) - 0.5) < 1e-5


@pytest.fixture
def harness(harness_factory):
    h = harness_factory("--rate", "500", "--device", "mpu6050")
    assert h.command("start") == "ok"
    return h


def test_c_example(harness):
    check_rows(run([os.environ["ACCEL_CLIENT_C"], "20"], harness.path), 20)
    check_rows(run([os.environ["ACCEL_CLIENT_C"], "5", "50"], harness.path), 5, step=10)


def test_c_poll_example(harness):
    lines = run([os.environ["ACCEL_POLL_C"], "20"], harness.path)
    assert lines[0] == "# mpu6050, , calibrated 0, t_ns on realtime", lines
    check_rows(lines, 20)


def test_python_examples(harness):
    python = sys.executable
    check_rows(run([python, os.path.join(EXAMPLES, "accel_client.py"), "20"], harness.path), 20)
    check_rows(run([python, os.path.join(EXAMPLES, "accel_client.py"), "5", "100"],
                   harness.path), 5, step=5)
    lines = run([python, os.path.join(EXAMPLES, "accel_async.py"), "20"], harness.path)
    assert lines[0] == "# mpu6050 uncalibrated"
    check_rows(lines, 20, raw=True)


def expected_gyro(seq):
    """The stream harness's angular rate of reading `seq` (--gyro)."""
    return ((seq % 1000) / 1000, -0.25, 0.125)


def check_imu_rows(lines, count):
    rows = [line.split() for line in lines]
    assert len(rows) == count, lines
    for row in rows:
        seq = int(row[0])
        assert abs(float(row[2]) - expected_x(seq)) < 1e-5 and abs(float(row[4]) - 9.80665) < 1e-5
        assert all(abs(float(got) - want) < 1e-5
                   for got, want in zip(row[5:], expected_gyro(seq), strict=True)), row


def test_imu_examples_print_the_gyro_of_the_same_sample(harness_factory):
    harness = harness_factory("--rate", "500", "--device", "mpu6050", "--gyro")
    assert harness.command("start") == "ok"
    check_imu_rows(run([os.environ["IMU_CLIENT_C"], "20"], harness.path), 20)
    check_imu_rows(run([sys.executable, os.path.join(EXAMPLES, "imu_client.py"), "20"],
                       harness.path), 20)


@pytest.mark.parametrize("binary", [False, True])
def test_module_gyro_raw(harness_factory, binary):
    """Protocol minor 4: gyro_raw=True brings the gyro and its uncorrected
    rates and registers, in both formats."""
    harness = harness_factory("--rate", "500", "--device", "mpu6050", "--gyro")
    assert harness.command("start") == "ok"
    with accelcal.Client(harness.path, gyro_raw=True, binary=binary, timeout=20) as client:
        readings = [client.read() for _ in range(20)]
        assert client.info.gyro_raw is True and client.info.gyro is True
    for r in readings:
        want = expected_gyro(r.seq)
        assert all(abs(g - w) < 1e-6 for g, w in zip(r.gyro, want, strict=True)), r
        assert all(abs(g - w - 0.02) < 1e-6 for g, w in zip(r.gyro_raw, want, strict=True)), r
        assert r.gcounts == (r.seq % 1000, -235, 117), r
    # Asked for gyro alone, or on a device without one: None.
    with accelcal.Client(harness.path, gyro=True, binary=binary, timeout=20) as client:
        r = client.read()
        assert r.gyro is not None and r.gyro_raw is None and r.gcounts is None
        assert client.info.gyro_raw is False


@pytest.mark.parametrize("binary", [False, True])
def test_module_gyro_raw_without_a_gyro(harness, binary):
    with accelcal.Client(harness.path, gyro_raw=True, binary=binary, timeout=20) as client:
        readings = [client.read() for _ in range(5)]
        assert client.info.gyro_raw is True and client.info.has_gyro is False
    assert all(r.gyro is None and r.gyro_raw is None and r.gcounts is None for r in readings)


@pytest.mark.parametrize("example", ["c", "python"])
def test_imu_examples_say_when_the_device_has_no_gyro(harness, example):
    cmd = ([os.environ["IMU_CLIENT_C"], "5"] if example == "c"
           else [sys.executable, os.path.join(EXAMPLES, "imu_client.py"), "5"])
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                            env=dict(os.environ, ACCELCAL_SOCKET=harness.path))
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr.strip().endswith("has no gyroscope"), result.stderr


def test_module_hello_and_negotiation(harness):
    with accelcal.Client(harness.path, rate_hz=100, raw=True, binary=True, timeout=20) as client:
        info = client.info
        assert (info.proto, info.proto_minor, info.clock) == (1, 4, "realtime")
        assert info.device == "mpu6050" and info.rate_hz == 500 and not info.calibrated
        readings = [client.read() for _ in range(10)]
        assert info.format == "binary" and info.decimation == 5 and info.client_rate_hz == 100
        assert readings[0].connected and not readings[1].connected
        for a, b in zip(readings, readings[1:]):
            assert b.seq - a.seq == 5
        for r in readings:
            assert abs(r.x - expected_x(r.seq)) < 1e-6 and abs(r.z - 9.80665) < 1e-5
            assert abs(r.raw[0] - r.x - 0.5) < 1e-6 and r.counts[2] == 16400
            assert r.temp_c is None


def test_module_reports_dropped_readings(harness_factory):
    harness = harness_factory("--queue-limit", "8192")
    with accelcal.Client(harness.path, timeout=20) as client:
        for _ in range(10):
            assert harness.command("publish 5000") == "ok"
        assert harness.stats()["dropped"] > 0
        # DROPPED comes just before the next reading delivered: one more is
        # published whenever the client has read all it got.
        previous, seen, count = None, 0, 0
        while previous is None or previous <= 50000:
            r = client.read(timeout=0.2)
            if r is None:
                assert harness.command("publish 1") == "ok"
                continue
            if previous is not None:
                assert r.seq == previous + 1 + r.dropped
            previous = r.seq
            seen += r.dropped
            count += 1
        assert seen == harness.stats()["dropped"] == client.info.dropped
        assert count + seen == previous


def test_module_reconnects_when_the_server_restarts(harness_factory):
    first = harness_factory()
    client = accelcal.Client(first.path, timeout=20).connect(20)
    assert first.command("publish 3") == "ok"
    assert [client.read().seq for _ in range(3)] == [1, 2, 3]
    first.close()
    second = harness_factory()
    assert second.path == first.path
    while second.stats()["clients"] == 0:
        assert client.read(timeout=0.1) is None  # notices, and reconnects
    assert second.command("publish 2") == "ok"
    r = client.read()
    assert r.seq == 1 and r.connected and client.info.connections == 2
    client.close()
    with pytest.raises(ValueError):
        client.read()


def test_module_without_reconnection_raises(harness_factory):
    harness = harness_factory()
    client = accelcal.Client(harness.path, reconnect=False, timeout=20).connect(20)
    harness.close()
    with pytest.raises(ConnectionError):
        client.read()


def test_asyncio_client(harness):
    async def main():
        async with accelcal.AsyncClient(harness.path, rate_hz=250) as client:
            readings = []
            async for r in client:
                readings.append(r)
                if len(readings) == 10:
                    break
            return client.info, readings

    info, readings = asyncio.run(asyncio.wait_for(main(), 30))
    assert info.decimation == 2
    assert all(b.seq - a.seq == 2 for a, b in zip(readings, readings[1:]))


def test_decoder_skips_what_it_does_not_know():
    info = accelcal.Info()
    decoder = accelcal._protocol.Decoder(info)
    data = (b'{"class":"HELLO","proto":1,"proto_minor":9,"device":"m\\u001b[2J","new":[1,{}]}\n'
            + b"x" * 40000 + b"\n"
            + b'[1,2]\n{"class":"NEW"}\n{"class":"ACCEL","seq":"1","t_ns":0,"x":0,"y":0,"z":0}\n'
            + b'{"class":"ACCEL","seq":7,"t_ns":1,"x":1,"y":null,"z":3,"temp_c":20.5,"f":{}}\n')
    readings = [r for i in range(0, len(data), 1000) for r in decoder.feed(data[i:i + 1000])]
    assert [r.seq for r in readings] == [7]
    assert readings[0].temp_c == 20.5 and readings[0].connected
    assert readings[0].y != readings[0].y  # null: NaN
    assert info.proto_minor == 9 and info.device == "m?[2J"
    assert info.protocol_errors == 3  # the long line, the array, the string seq
    with pytest.raises(accelcal.ProtocolError):
        list(decoder.feed(b'{"class":"HELLO","proto":2}\n'))
