# SPDX-License-Identifier: LGPL-2.1-or-later
"""The emulated MPU6050's gyroscope as real libiio tools see it: the anglvel
channels of the driver, a bias, a scale error, noise and a temperature
coefficient, and rates that follow the board's simulated rotation."""

import math
import struct
import subprocess
import time

import pytest

from emu_client import EmuClient
from mpu6050_gyro import rotate

SIX_AXES = ("accel_x", "accel_y", "accel_z", "anglvel_x", "anglvel_y", "anglvel_z", "timestamp")


def iio(*args, check=True):
    return subprocess.run(args, capture_output=True, text=True, check=check, timeout=30)


def readdev_cmd(samples, channels=SIX_AXES, buffer_size=8):
    return ["iio_readdev", "-u", "local:", "-t", "trigger0", "-b", str(buffer_size),
            "-s", str(samples), "mpu6050", *channels]


def six_axis_records(data):
    # accel xyz + anglvel xyz = 12 bytes, the timestamp aligned to 8: 24 a record.
    assert len(data) % 24 == 0
    return [(struct.unpack(">3h", data[i:i + 6]), struct.unpack(">3h", data[i + 6:i + 12]),
             struct.unpack("<q", data[i + 16:i + 24])[0]) for i in range(0, len(data), 24)]


def read_six(samples):
    return six_axis_records(subprocess.run(readdev_cmd(samples), capture_output=True, check=True,
                                           timeout=60).stdout)


def mean(rows, axis):
    return sum(r[axis] for r in rows) / len(rows)


def inverse(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    adj = [[e * i - f * h, c * h - b * i, b * f - c * e],
           [f * g - d * i, a * i - c * g, c * d - a * f],
           [d * h - e * g, b * g - a * h, a * e - b * d]]
    return [[v / det for v in row] for row in adj]


def mat_vec(m, v):
    return [sum(m[r][c] * v[c] for c in range(3)) for r in range(3)]


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def angle_deg(a, b):
    a, b = unit(a), unit(b)
    return math.degrees(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(a, b))))))


def test_the_drivers_anglvel_channels(emu):
    info = iio("iio_info", "-u", "local:").stdout
    for index, axis in enumerate("xyz", start=4):
        assert "anglvel_%s:  (input, index: %d, format: be:S16/16>>0)" % (axis, index) in info
    dev = "/sys/bus/iio/devices/iio:device0/"
    with open(dev + "in_anglvel_scale") as f:
        assert f.read() == "0.001064724\n"  # +-2000 deg/s, the driver's default
    with open(dev + "in_anglvel_scale_available") as f:
        assert f.read() == "0.000133090 0.000266181 0.000532362 0.001064724\n"


def test_truth_is_within_the_datasheet(emu):
    g = EmuClient.truth()["gyro"]
    assert all(abs(b) <= math.radians(3.0) for b in g["bias"])
    assert all(abs(g["gain"][i][i] - 1) <= 0.03 for i in range(3))
    assert all(abs(g["gain"][i][j]) <= 0.02 for i in range(3) for j in range(3) if i != j)
    assert all(abs(c) <= math.radians(0.02) for c in g["bias_temp_coef"])
    assert g["noise_density"] == pytest.approx(math.radians(0.005))


def test_at_rest_the_gyro_reads_its_bias(emu):
    recs = read_six(200)
    truth = EmuClient.truth()["gyro"]
    scale = emu.status()["anglvel_scale"]
    for axis in range(3):
        rates = [r[1][axis] for r in recs]
        # 0.005 deg/s/sqrt(Hz) over 21 Hz: 0.02 deg/s, 0.4 counts; the mean of
        # 200 is within a tenth of a count of the bias plus rounding.
        assert mean([[x] for x in rates], 0) == pytest.approx(truth["bias"][axis] / scale, abs=0.3)
        assert max(rates) - min(rates) <= 6  # noise, not motion
    # Accelerometer records are the ones they always were.
    assert mean([r[0] for r in recs], 2) == pytest.approx(emu.status()["true_counts"][2], abs=10)


def test_the_bias_moves_with_the_die_temperature(emu):
    truth = EmuClient.truth()["gyro"]
    scale = emu.status()["anglvel_scale"]
    cold = emu.status()["true_gyro_counts"]
    emu.temperature("set", 45)
    hot = emu.status()["true_gyro_counts"]
    for axis in range(3):
        assert (hot[axis] - cold[axis]) * scale == pytest.approx(
            truth["bias_temp_coef"][axis] * 20, rel=1e-9, abs=1e-12)
    recs = read_six(100)
    assert mean([r[1] for r in recs], 0) == pytest.approx(hot[0], abs=0.4)


def test_a_spin_reads_through_the_gain_and_the_full_scale(emu):
    truth = EmuClient.truth()["gyro"]
    # +-250 deg/s: 7.5 counts per mrad/s.
    iio("iio_attr", "-u", "local:", "-c", "mpu6050", "anglvel_z", "scale", "0.000133090")
    assert emu.status()["anglvel_scale"] == pytest.approx(133090e-9)
    emu.command("rotate 0 0 0.5 30")
    status = emu.status()
    assert status["angular_rate"] == [0.0, 0.0, 0.5]
    want = [(truth["gain"][i][2] * 0.5 + truth["bias"][i]) / 133090e-9 for i in range(3)]
    assert status["true_gyro_counts"] == pytest.approx(want, rel=1e-9)
    raws = [int(iio("iio_attr", "-u", "local:", "-c", "mpu6050", "anglvel_z", "raw").stdout)
            for _ in range(5)]
    assert abs(sum(raws) / 5 - want[2]) < 3  # polled raw attributes carry it too
    # A spin about the vertical leaves gravity where it is.
    assert status["direction"] == pytest.approx([0, 0, 1], abs=1e-12)
    emu.still()
    assert emu.status()["angular_rate"] == [0.0, 0.0, 0.0]


def test_a_turn_between_poses_integrates_to_the_change_of_attitude(emu):
    """Between two rests the gyro's rates, corrected with its truth and
    integrated, turn the first pose's gravity direction into the second's."""
    truth = EmuClient.truth()
    g = truth["gyro"]
    scale = emu.status()["anglvel_scale"]
    period = 1 / truth["rate"]
    reader = subprocess.Popen(readdev_cmd(250), stdout=subprocess.PIPE)
    time.sleep(1.0)
    target = unit([0.6, -0.5, 0.62])
    mark = emu.turn(*target, 2.0)  # 100 periods at 50 Hz
    data, _ = reader.communicate(timeout=60)
    assert reader.returncode == 0
    recs = six_axis_records(data)
    first = next(i for i, r in enumerate(recs) if r[2] == mark["t_ns"])
    moving = recs[first:first + 100]
    before, after = recs[:first], recs[first + 100:]
    assert len(before) > 20 and len(after) > 20
    # The rate during the turn: constant, about the axis across both poses.
    g_inv = inverse(g["gain"])
    rates = [mat_vec(g_inv, [c * scale - b for c, b in zip(r[1], g["bias"])]) for r in moving]
    expected_speed = math.radians(angle_deg([0, 0, 1], target)) / 2.0
    assert all(math.sqrt(sum(w * w for w in rate)) == pytest.approx(expected_speed, rel=0.02)
               for rate in rates)
    assert all(abs(c * scale - b) < 3 * scale for r in before + after
               for c, b in zip(r[1], g["bias"]))  # at rest: the bias alone
    # Integrate: each sample turns the world-fixed direction by -w dt.
    s_true, o_true = truth["S_true"], truth["O_true"]

    def gravity_dir(rows):
        v = [mean([r[0] for r in rows], axis) * truth["scale"] - o for axis, o in enumerate(o_true)]
        return unit(mat_vec(s_true, v))

    d = gravity_dir(before)
    for w in rates:
        speed = math.sqrt(sum(x * x for x in w))
        d = rotate(d, [-x / speed for x in w], speed * period)
    assert angle_deg(d, gravity_dir(after)) < 0.5
    assert angle_deg(gravity_dir(after), target) < 0.3
    assert emu.status()["direction"] == pytest.approx(target, abs=1e-9)


@pytest.mark.parametrize("args", ["turn 0 0 0 1", "turn 1 0 0 0", "turn 1 0 0 -1",
                                  "turn 1 0 nan 1", "rotate 0 0 100 1", "rotate 0 0 1 inf",
                                  "rotate 0 0 1", "rotate 0 0 1 1e9"])
def test_motion_commands_reject_bad_arguments(emu, args):
    with pytest.raises(Exception):
        emu.command(args)
    assert emu.status()["angular_rate"] == [0.0, 0.0, 0.0]
    assert emu.status()["direction"] == pytest.approx([0, 0, 1])
