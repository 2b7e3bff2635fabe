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


def test_offset_moves_the_readings_and_restore_ends_it(emu):
    before = emu.status()["true_counts"]
    scale = emu.status()["scale"]
    emu.offset(0.03, -0.02, 0.01)  # m/s^2: 50, -33, 17 counts
    after = emu.status()
    assert after["offset_drift"] == [0.03, -0.02, 0.01]
    for axis, d in enumerate((0.03, -0.02, 0.01)):
        assert after["true_counts"][axis] - before[axis] == pytest.approx(d / scale, abs=0.5)
    recs = records(read_dev(200, 8))
    assert abs(sum(r[0] for r in recs) / len(recs) - after["true_counts"][0]) < 10
    with pytest.raises(Exception):
        emu.command("offset 0 0 5")
    emu.command("restore")
    assert emu.status()["offset_drift"] == [0.0, 0.0, 0.0]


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


def calibbias():
    return [int(iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_" + axis,
                    "calibbias").stdout) for axis in "xyz"]


def test_offset_registers_start_at_the_factory_trim_and_shift_the_output(emu):
    assert calibbias() == [-2915, 1601, 1234]
    before = emu.status()["true_counts"]
    # Means of 200 samples: ~30 counts of noise each makes the difference of
    # two means ~3 counts (1 sigma), well inside the 15 allowed.
    z0 = sum(r[2] for r in records(read_dev(200, 8))) / 200
    # -12 and +4 units of 1/2048 g: -96 and +32 counts at +-2 g; on z, bit 0
    # alone (the chip's temperature-compensation flag) changes nothing.
    for axis, value in zip("xyz", (-2927, 1605, 1235)):
        iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_" + axis, "calibbias", str(value))
    assert calibbias() == [-2927, 1605, 1235]
    status = emu.status()
    assert status["offset_counts"] == [-96, 32, 0]
    assert [a - b for a, b in zip(status["true_counts"], before)] == pytest.approx([-96, 32, 0])
    recs = records(read_dev(200, 8))
    assert abs(sum(r[2] for r in recs) / 200 - z0) < 15  # noise ~30 counts/sample
    assert abs(sum(r[0] for r in recs) / 200 - (before[0] - 96)) < 15
    # At +-16 g one unit is one count.
    iio("iio_attr", "-u", "local:", "-c", "mpu6050", "accel_x", "scale", "0.004785")
    assert emu.status()["offset_counts"] == [-12, 4, 0]
    # A power cycle brings the factory trim back.
    emu.unplug()
    emu.plug()
    assert calibbias() == [-2915, 1601, 1234]
    assert emu.status()["offset_counts"] == [0, 0, 0]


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


# ----- temperature (docs/emulator.md, "Temperature") -----------------------

def temp_c(raw):
    # What the driver's attributes say: m degC = (raw + in_temp_offset) * in_temp_scale.
    return (raw + 12420) * 2.941176 / 1000


def read_temp_attr():
    return int(iio("iio_attr", "-u", "local:", "-c", "mpu6050", "temp", "raw").stdout)


def temp_records(data):
    # accel xyz + temp = 8 bytes, timestamp aligned to 8: 16 bytes a record.
    assert len(data) % 16 == 0
    return [struct.unpack(">hhhh", data[i:i + 8]) + struct.unpack("<q", data[i + 8:i + 16])
            for i in range(0, len(data), 16)]


def test_temperature_attributes_are_the_drivers(emu):
    with open(os.path.join(DEV, "in_temp_offset")) as f:
        assert f.read() == "12420\n"
    with open(os.path.join(DEV, "in_temp_scale")) as f:
        assert f.read() == "2.941176\n"
    assert "temp:  (input, index: 3, format: be:S16/16>>0)" in iio("iio_info", "-u", "local:").stdout
    assert temp_c(read_temp_attr()) == pytest.approx(25.0, abs=0.02)
    thermal = EmuClient.truth()["thermal"]
    assert thermal["reference_c"] == 25.0
    # The seed's part is within the datasheet: 0.5, 0.5, 0.9 mg/degC, 0.02 %/degC.
    for c, bound in zip(thermal["offset_drift_mg_per_c"], (0.5, 0.5, 0.9)):
        assert abs(c) <= bound
    assert abs(thermal["sensitivity_drift_ppm_per_c"]) <= 200


def test_temperature_set_moves_the_register_and_the_offset(emu):
    emu.temperature("drift", 1.0, -0.5, 0.8)
    emu.temperature("sensitivity", 0)
    cold = emu.status()["true_counts"]
    emu.temperature("set", 45)
    assert temp_c(read_temp_attr()) == pytest.approx(45.0, abs=0.02)
    hot = emu.status()["true_counts"]
    scale = EmuClient.truth()["scale"]
    for axis, mg in enumerate((20.0, -10.0, 16.0)):  # 20 degC times the drift
        assert (hot[axis] - cold[axis]) * scale == pytest.approx(mg * 1e-3 * 9.80665, rel=1e-6)
    state = emu.temperature()
    assert state["die_c"] == pytest.approx(45.0)
    assert state["offset_shift_mg"] == pytest.approx([20.0, -10.0, 16.0])


def test_quadratic_drift_and_sensitivity(emu):
    emu.temperature("drift", 0, 0, 0, 0.01, 0, 0)
    emu.temperature("sensitivity", 200)
    cold = emu.status()["true_counts"]
    emu.temperature("set", 15)
    hot = emu.status()["true_counts"]
    scale = EmuClient.truth()["scale"]
    assert (hot[0] - cold[0]) * scale == pytest.approx(0.01 * 100 * 1e-3 * 9.80665, rel=1e-3)
    # z carries ~1 g: -10 degC at 200 ppm/degC is -0.2 % of it (offsets aside).
    o_z = EmuClient.truth()["O_true"][2]
    assert (hot[2] * scale - o_z) / (cold[2] * scale - o_z) == pytest.approx(1 - 0.002, abs=1e-9)


def test_buffered_capture_carries_the_warm_up(emu):
    emu.temperature("warmup", 10, 1.0)
    data = read_dev(100, 2, channels=("accel_x", "accel_y", "accel_z", "temp", "timestamp"))
    recs = temp_records(data)
    assert len(recs) == 100
    temps = [temp_c(r[3]) for r in recs]
    assert temps[0] < 25 + 10 * (1 - math.exp(-1.5))  # read_dev starts well within 1.5 s
    assert temps[-1] - temps[0] > 3
    # Exponential: each record's temperature against the one 1 s (50 records) later.
    for a, b in zip(temps[:50], temps[50:]):
        assert 35 - b == pytest.approx((35 - a) * math.exp(-1.0), abs=0.05)
    assert emu.temperature()["die_c"] > temps[-1] - 0.05


def test_scripted_ambient_curve(emu):
    import time
    emu.temperature("curve", 0.5, 30, 1.0, 20)
    time.sleep(0.25)
    assert 25 < temp_c(read_temp_attr()) < 30
    time.sleep(1.0)
    assert temp_c(read_temp_attr()) == pytest.approx(20.0, abs=0.02)
    emu.temperature("ramp", 40, 100)
    state = emu.temperature()
    assert state["curve"][-1] == pytest.approx([100, 40], abs=0.1)


def test_restore_brings_back_the_start_temperature(emu):
    emu.temperature("set", 60)
    emu.restore()
    assert emu.temperature()["die_c"] == pytest.approx(25.0)
    assert temp_c(read_temp_attr()) == pytest.approx(25.0, abs=0.02)


@pytest.mark.parametrize("args", ["set 200", "set nan", "ramp 30 -1", "curve 5 30 2 31",
                                  "curve 1", "drift 1 2", "drift 100 0 0", "warmup 10 0",
                                  "sensitivity 1e9", "bogus"])
def test_temperature_command_rejects_bad_arguments(emu, args):
    with pytest.raises(Exception):
        emu.command("temperature " + args)
    assert emu.temperature()["die_c"] == pytest.approx(25.0)
