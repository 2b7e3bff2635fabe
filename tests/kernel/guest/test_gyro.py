# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyroscope through the real inv_mpu6050 driver on the emulated chip:
its anglvel channels, full scales and buffered records, against the chip's
true rate, gain, bias, noise and temperature drift (mpu6050_chip.c).
Runs in the kernel rig's guest: rig_test.py test_gyro."""
import statistics
import struct
import subprocess
import unittest
from contextlib import contextmanager

import rig_test
from chip import PARAMS, read_attr, wait_for, write_attr, write_errno

LSB_PER_DPS = 131  # at +-250 deg/s, halved at each full-scale step
SCALES = ("0.000133090", "0.000266181", "0.000532362", "0.001064724")  # rad/s per LSB


def tdiv(a, b):
    """C's integer division (truncation toward zero), as the chip's div_s64."""
    q = abs(a) // abs(b)
    return q if (a < 0) == (b < 0) else -q


def read_vector(name):
    return [int(v) for v in read_attr(PARAMS / name).split(",")]


def write_vector(name, values):
    write_attr(PARAMS / name, ",".join(str(int(v)) for v in values))


def expected_counts(full_scale, temp_mc=25000):
    """What the chip's gyro outputs without noise (mpu6050_chip.c)."""
    rate, gain = read_vector("gyro"), read_vector("gyro_gain")
    bias, drift = read_vector("gyro_bias"), read_vector("gyro_temp_drift")
    out = []
    for i in range(3):
        mdps = (tdiv(sum(gain[i * 3 + j] * rate[j] for j in range(3)), 1_000_000) + bias[i]
                + tdiv(drift[i] * (temp_mc - 25000), 1000))
        milli = mdps * LSB_PER_DPS
        half = (500 if milli >= 0 else -500) << full_scale
        out.append(max(-32768, min(32767, tdiv(milli + half, 1000 << full_scale))))
    return out


def raw(device):
    return [int(read_attr(device / f"in_anglvel_{a}_raw")) for a in "xyz"]


def readdev(samples, channels):
    return subprocess.run(["iio_readdev", "-u", "local:", "-T", "5000", "-b", "10", "-s",
                           str(samples), "mpu6050", *channels],
                          capture_output=True, check=True).stdout


@contextmanager
def gyro_state(device, rate=(0, 0, 0), noise=0, scale=SCALES[3]):
    saved_noise = read_attr(PARAMS / "gyro_noise")
    write_attr(PARAMS / "gyro_noise", noise)
    write_vector("gyro", rate)
    write_attr(device / "in_anglvel_scale", scale)
    try:
        yield SCALES.index(scale)
    finally:
        write_vector("gyro", (0, 0, 0))
        write_attr(PARAMS / "gyro_noise", saved_noise)
        write_attr(device / "in_anglvel_scale", SCALES[3])
        write_attr(PARAMS / "temp", 25000)


class GyroTest(unittest.TestCase):
    def setUp(self):
        self.chip = rig_test.chip()
        self.device = rig_test.device()

    def test_the_driver_exposes_the_anglvel_channels(self):
        self.assertEqual(read_attr(self.device / "in_anglvel_scale"), SCALES[3])  # +-2000 deg/s
        self.assertEqual(read_attr(self.device / "in_anglvel_scale_available"), " ".join(SCALES))
        for index, axis in enumerate("xyz", start=4):
            scan = self.device / "scan_elements"
            self.assertEqual(read_attr(scan / f"in_anglvel_{axis}_index"), str(index))
            self.assertEqual(read_attr(scan / f"in_anglvel_{axis}_type"), "be:s16/16>>0")

    def test_raw_reads_are_the_bias_then_the_rate_through_the_gain(self):
        with gyro_state(self.device) as fs:
            want = expected_counts(fs)
            self.assertTrue(wait_for(lambda: raw(self.device) == want, f"bias counts {want}"))
            self.assertTrue(all(want), want)  # a bias on every axis
        rate = (100_000, -40_000, 175_000)  # milli-degrees/s, inside +-250 deg/s
        with gyro_state(self.device, rate=rate, scale=SCALES[0]) as fs:
            self.assertEqual(fs, 0)
            want = expected_counts(fs)
            self.assertTrue(wait_for(lambda: raw(self.device) == want, f"rate counts {want}"))
            # 100 deg/s at 131 LSB per deg/s, through a gain of 1 +- 3 %.
            self.assertAlmostEqual(want[0], 13100, delta=0.05 * 13100)
            # The driver's scale turns it back into rad/s.
            self.assertAlmostEqual(want[2] * float(SCALES[0]), 3.054, delta=0.05 * 3.054)

    def test_the_bias_follows_the_die_temperature(self):
        with gyro_state(self.device, scale=SCALES[0]) as fs:
            cold = expected_counts(fs)
            write_attr(PARAMS / "temp", 45000)
            hot = expected_counts(fs, 45000)
            self.assertTrue(wait_for(lambda: raw(self.device) == hot, f"hot counts {hot}"))
        drift = read_vector("gyro_temp_drift")
        for axis in range(3):  # 20 degC of drift in milli-degrees/s, 0.131 LSB each
            self.assertAlmostEqual(hot[axis] - cold[axis], drift[axis] * 20 * 0.131, delta=1)

    def test_iio_readdev_streams_the_gyro(self):
        rate = (-500_000, 250_000, 1_000_000)  # up to 1000 deg/s: needs +-2000
        with gyro_state(self.device, rate=rate) as fs:
            want = expected_counts(fs)
            out = readdev(50, ("anglvel_x", "anglvel_y", "anglvel_z", "timestamp"))
        # gyro xyz (the driver's own mask) + timestamp: 6 bytes, pad, 8.
        self.assertEqual(len(out), 50 * 16)
        records = [struct.unpack_from(">hhh", out, 16 * i) for i in range(50)]
        self.assertEqual(set(records), {tuple(want)})

    def test_all_six_axes_and_the_noise(self):
        with gyro_state(self.device, noise=300) as fs:  # 0.3 deg/s RMS: 4.9 LSB at +-2000
            want = expected_counts(fs)
            out = readdev(200, ("accel_x", "accel_y", "accel_z", "anglvel_x", "anglvel_y",
                                "anglvel_z", "timestamp"))
        self.assertEqual(len(out), 200 * 24)
        records = [struct.unpack_from(">6h", out, 24 * i) for i in range(200)]
        accel = self.chip.expected_counts(self.chip.accel())
        for axis in range(3):
            rates = [r[3 + axis] for r in records]
            self.assertAlmostEqual(statistics.mean(rates), want[axis], delta=1.5)
            self.assertAlmostEqual(statistics.pstdev(rates), 300 * 0.0164, delta=1.5)
            self.assertAlmostEqual(statistics.mean(r[axis] for r in records), accel[axis], delta=10)

    def test_bad_parameters_are_refused(self):
        for name, value in (("gyro", "1,2"), ("gyro", "1,2,x"), ("gyro_gain", "1,2,3"),
                            ("gyro_bias", "200000000,0,0"), ("gyro_temp_drift", "")):
            before = read_attr(PARAMS / name)
            self.assertNotEqual(write_errno(PARAMS / name, value), 0, (name, value))
            self.assertEqual(read_attr(PARAMS / name), before)


if __name__ == "__main__":
    unittest.main()
