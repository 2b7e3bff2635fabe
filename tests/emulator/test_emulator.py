# SPDX-License-Identifier: LGPL-2.1-or-later
"""The emulated MPU6050 as real libiio tools see it.  Runs inside
emulated-mpu6050 (see meson.build); each check fails loudly if the emulator
drifts from docs/inv_mpu6050-abi.md."""

import math
import os
import struct
import subprocess

import pytest

from emu_client import EmuClient

DEV = "/sys/bus/iio/devices/iio:device0"


def iio(*args, check=True):
    return subprocess.run(args, capture_output=True, text=True, check=check, timeout=30)


def read_dev(samples, buffer_size, channels=("accel_x", "accel_y", "accel_z", "timestamp")):
    out = subprocess.run(["iio_readdev", "-u", "local:", "-t", "trigger0", "-b", str(buffer_size),
                          "-s", str(samples), "mpu6050", *channels],
                         capture_output=True, check=True, timeout=60)
    return out.stdout


def records(data):
    assert len(data) % 16 == 0
    return [struct.unpack(">hhh2x", data[i:i + 8]) + struct.unpack("<q", data[i + 8:i + 16])
            for i in range(0, len(data), 16)]


@pytest.fixture
def emu():
    with EmuClient() as client:
        client.command("orient 0 0 1")
        client.command("still")
        client.command("normal")
        yield client
        client.command("restore")


def test_iio_info_lists_the_device(emu):
    info = iio("iio_info", "-u", "local:").stdout
    assert "iio:device0: mpu6050 (buffer capable)" in info
    assert "trigger0: mpu6050-dev0" in info
    assert "accel_x:  (input, index: 0, format: be:S16/16>>0)" in info
    assert "timestamp:  (input, index: 7, format: le:S64/64>>0)" in info
    assert "Current trigger: trigger0(mpu6050-dev0)" in info
    assert "scale value: 0.000598" in info


def test_attributes_end_in_newline_like_sysfs(emu):
    for name in ("name", "in_accel_scale", "sampling_frequency", "in_accel_x_raw",
                 "scan_elements/in_accel_x_type", "trigger/current_trigger"):
        with open(os.path.join(DEV, name), "rb") as f:
            assert f.read().endswith(b"\n"), name


def test_buffered_capture_has_exact_spacing_and_follows_gravity(emu):
    recs = records(read_dev(100, 2))
    assert len(recs) == 100
    steps = {b[3] - a[3] for a, b in zip(recs, recs[1:])}
    assert steps == {20_000_000}  # 50 Hz, no lost or repeated record
    truth = EmuClient.truth()
    z = sum(r[2] for r in recs) / len(recs)
    expected = emu.status()["true_counts"][2]
    assert abs(z - expected) < 30  # noise ~30 counts/sample at 50 Hz
    assert abs(expected * truth["scale"] - (9.80665 / truth["S_true"][2][2]) - truth["O_true"][2]) < 0.2


def test_orientation_changes_the_raw_attributes(emu):
    emu.orient(1, 0, 0)
    target = emu.status()["true_counts"]
    values = []
    for _ in range(20):
        values.append(int(iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_x", "raw").stdout))
    assert abs(sum(values) / len(values) - target[0]) < 40
    assert abs(target[0]) > 15000


def test_sampling_frequency_is_normalised_like_the_driver(emu):
    iio("iio_attr", "-u", "local:", "-d", "mpu6050", "sampling_frequency", "300")
    out = iio("iio_attr", "-u", "local:", "-d", "mpu6050", "sampling_frequency").stdout.strip()
    assert out == "333"
    iio("iio_attr", "-u", "local:", "-d", "mpu6050", "sampling_frequency", "2000", check=False)
    assert emu.status()["sampling_frequency"] == 333  # refused, kept
    recs = records(read_dev(30, 8))
    assert {b[3] - a[3] for a, b in zip(recs, recs[1:])} == {3_000_000}


def test_scale_writes_follow_the_table(emu):
    iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_x", "scale", "0.002392")
    assert emu.status()["scale"] == pytest.approx(0.002392)
    iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_x", "scale", "0.5", check=False)
    with open(os.path.join(DEV, "in_accel_scale")) as f:
        assert f.read() == "0.002392\n"
    target = emu.status()["true_counts"]
    assert abs(target[2] - 9.80665 / 0.002392) < 300


def test_only_enabled_channels_are_in_the_record(emu):
    data = read_dev(10, 2, channels=("accel_x", "accel_y", "accel_z"))
    assert len(data) == 60  # accel xyz alone: 6 bytes, no timestamp


def test_unplug_and_plug(emu):
    emu.unplug()
    assert not os.path.exists(DEV)
    assert not os.path.exists("/dev/iio:device0")
    proc = iio("iio_info", "-u", "local:", check=False)
    assert "mpu6050" not in proc.stdout
    emu.plug()
    assert os.path.exists("/dev/iio:device0")
    assert len(records(read_dev(10, 2))) == 10


def test_modes_and_errors(emu):
    emu.saturate()
    recs = records(read_dev(5, 1))
    assert all(abs(v) >= 32767 for r in recs for v in r[:3])
    emu.freeze()
    recs = records(read_dev(5, 1))
    assert len({r[:3] for r in recs}) == 1
    emu.normal()
    emu.shake(5.0)
    recs = records(read_dev(50, 2))
    spread = max(r[2] for r in recs) - min(r[2] for r in recs)
    assert spread * 0.000598 > 3.0
    with pytest.raises(Exception):
        emu.command("orient 0 0 0")
    with pytest.raises(Exception):
        emu.command("bogus")


def test_fifo_overflow_is_counted(emu):
    # Enable the buffer by hand and never read: records beyond the FIFO are dropped.
    fd = os.open("/dev/iio:device0", os.O_RDWR | os.O_NONBLOCK)
    try:
        with open(os.path.join(DEV, "scan_elements/in_accel_x_en"), "w") as f:
            f.write("1")
        iio("iio_attr", "-u", "local:", "-d", "mpu6050", "sampling_frequency", "1000")
        with open(os.path.join(DEV, "buffer/enable"), "w") as f:
            f.write("1")
        import time
        deadline = time.monotonic() + 10
        while emu.status()["dropped"] == 0 and time.monotonic() < deadline:
            time.sleep(0.2)
        assert emu.status()["dropped"] > 0
    finally:
        with open(os.path.join(DEV, "buffer/enable"), "w") as f:
            f.write("0")
        os.close(fd)


def test_contexts_survive_concurrent_rewrites(emu):
    # The simulator rewrites raw attributes in place while libiio scans the
    # tree: no entry may ever vanish between readdir and stat.
    for _ in range(30):
        assert "iio:device0: mpu6050" in iio("iio_info", "-u", "local:").stdout


def test_emuctl_cli(emu):
    here = os.path.dirname(os.path.abspath(__file__))
    ok = subprocess.run([os.path.join(here, "emuctl"), "status"], capture_output=True, text=True)
    assert ok.returncode == 0
    assert '"present": true' in ok.stdout
    bad = subprocess.run([os.path.join(here, "emuctl"), "orient", "x"], capture_output=True,
                         text=True)
    assert bad.returncode == 1
    assert bad.stderr.startswith("emuctl: error")
