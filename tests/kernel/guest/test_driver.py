# SPDX-License-Identifier: LGPL-2.1-or-later
"""The real inv_mpu6050 driver on the emulated chip, without accelcald: the
behaviour the daemon relies on (docs/inv_mpu6050-abi.md), seen first hand.
Runs in the kernel rig's guest: rig_test.py test_driver."""
import errno
import re
import statistics
import struct
import subprocess
import unittest
from contextlib import contextmanager

import rig_test
from chip import (PARAMS, calibbias, find_trigger, read_attr, read_errno, run, wait_for, write_attr,
                  write_errno)
from iio_buffer import Buffer

FLAT = (0.0, 0.0, 1.0)
TILTED = (0.5, -0.3, 0.81)


def raw(device):
    return [int(read_attr(device / f"in_accel_{a}_raw")) for a in "xyz"]


def close(got, want, tolerance=1):
    return all(abs(a - b) <= tolerance for a, b in zip(got, want))


def wait_raw(device, want):
    """The chip latches a new sample every period: wait for one that matches."""
    return wait_for(lambda: close(raw(device), want), f"raw counts {want}")


def errname(code):
    return errno.errorcode.get(code, "OK")


def set_rate(device, hz):
    """Set sampling_frequency and apply it with a short buffer run.

    The 6.1 driver keeps a pending timestamp period across a change back to
    the current rate (inv_sensors_timestamp_update_odr() never clears
    new_mult): 500 Hz then 50 Hz with no buffer run in between stamps 50 Hz
    samples 2 ms apart.  See docs/kernel-rig.md."""
    write_attr(device / "sampling_frequency", hz)
    with Buffer(device):
        pass
    return int(read_attr(device / "sampling_frequency"))


@contextmanager
def rate(device, hz):
    saved = read_attr(device / "sampling_frequency")
    try:
        yield set_rate(device, hz)
    finally:
        set_rate(device, saved)


@contextmanager
def quiet(chip):
    """No noise, so that readings equal the chip's exact output."""
    saved = chip.noise()
    chip.set_noise(0)
    try:
        yield chip
    finally:
        chip.set_noise(saved)
        chip.set_accel(FLAT)


class DriverTest(unittest.TestCase):
    def setUp(self):
        self.chip = rig_test.chip()
        self.device = rig_test.device()

    def test_iio_info_lists_buffer_capable_device_and_trigger(self):
        out = run("iio_info", "-u", "local:").stdout
        self.assertRegex(out, r"iio:device\d+: mpu6050 \(buffer capable\)")
        self.assertRegex(out, r"trigger\d+: mpu6050-dev0")
        self.assertIsNotNone(find_trigger("mpu6050-dev0"))
        self.assertEqual(read_attr(self.device / "trigger" / "current_trigger"), "mpu6050-dev0")
        self.assertEqual(read_attr(self.device / "in_accel_scale"), "0.000598")
        self.assertEqual(read_attr(self.device / "sampling_frequency"), "50")

    def test_raw_reads_follow_the_true_acceleration(self):
        with quiet(self.chip):
            for g in (FLAT, TILTED, (-1.0, 0.0, 0.0)):
                self.chip.set_accel(g)
                self.assertTrue(wait_raw(self.device, self.chip.expected_counts(g)))

    def test_iio_readdev_streams_the_true_acceleration(self):
        self.chip.set_accel(TILTED)
        want = self.chip.expected_counts(TILTED)
        try:
            out = subprocess.run(
                ["iio_readdev", "-u", "local:", "-T", "5000", "-b", "10", "-s", "100",
                 "mpu6050", "accel_x", "accel_y", "accel_z", "timestamp"],
                capture_output=True, check=True).stdout
        finally:
            self.chip.set_accel(FLAT)
        self.assertEqual(len(out), 100 * 16)
        records = [struct.unpack_from(">hhh2x", out, 16 * i) + struct.unpack_from("<q", out, 16 * i + 8)
                   for i in range(100)]
        # noise = 1000 ug RMS = 16.4 counts: 8 sigma is beyond any chance.
        for record in records:
            self.assertTrue(close(record[:3], want, tolerance=131), (record, want))
        # The driver's own timestamps, spread over its estimate of the period.
        steps = [b[3] - a[3] for a, b in zip(records, records[1:])]
        self.assertTrue(all(s > 0 for s in steps))
        self.assertAlmostEqual(statistics.median(steps), 20e6, delta=2e6)

    def test_temperature_is_the_temp_out_register(self):
        # The driver's in_temp_offset/scale turn TEMP_OUT back into degC.
        offset = int(read_attr(self.device / "in_temp_offset"))
        scale = float(read_attr(self.device / "in_temp_scale"))
        self.assertEqual((offset, scale), (12420, 2.941176))
        try:
            for celsius in (25.0, 41.5, -10.0):
                self.chip.set_temperature(celsius)
                want = self.chip.expected_temp_raw(celsius)
                got = wait_for(lambda: int(read_attr(self.device / "in_temp_raw")) == want,
                               f"in_temp_raw {want}")
                self.assertTrue(got)
                self.assertAlmostEqual((want + offset) * scale / 1000, celsius, delta=1 / 340)
        finally:
            self.chip.set_temperature(25)

    def test_buffer_carries_the_temperature_and_the_drift_follows_it(self):
        # accel xyz + temp (the driver's own mask) + timestamp: 8 + 8 bytes.
        with quiet(self.chip):
            self.chip.set_temp_drift((1.0, 0.0, -0.5))
            self.chip.set_temperature(45)
            try:
                want = self.chip.expected_counts(FLAT)
                out = subprocess.run(
                    ["iio_readdev", "-u", "local:", "-T", "5000", "-b", "10", "-s", "40",
                     "mpu6050", "accel_x", "accel_y", "accel_z", "temp", "timestamp"],
                    capture_output=True, check=True).stdout
            finally:
                self.chip.set_temperature(25)
                self.chip.set_temp_drift((0.0, 0.0, 0.0))
        self.assertEqual(len(out), 40 * 16)
        records = [struct.unpack_from(">hhhh", out, 16 * i) for i in range(40)]
        # 20 degC at 1 mg/degC: x reads 20 mg = 328 counts above its 25 degC value.
        self.assertAlmostEqual(want[0] - self.chip.expected_counts(FLAT)[0], 0.020 * 16384, delta=1)
        for record in records:
            self.assertEqual(record[3], self.chip.expected_temp_raw(45))
            self.assertTrue(close(record[:3], want), (record, want))

    def test_calibbias_is_the_offset_register_with_its_factory_trim(self):
        device = self.device
        trim = self.chip.trim()
        self.assertEqual(calibbias(device), trim)
        # -12 units of 1/2048 g on x: 96 counts less at +-2 g, 12 at +-16 g;
        # +4 on y; on z only bit 0, the temperature-compensation flag.
        moved = [trim[0] - 12, trim[1] + 4, trim[2] ^ 1]
        try:
            with quiet(self.chip):
                for axis, value in zip("xyz", moved):
                    write_attr(device / f"in_accel_{axis}_calibbias", value)
                self.assertEqual(calibbias(device), moved)
                want = self.chip.expected_counts(FLAT, registers=moved)
                self.assertEqual([a - b for a, b in zip(want, self.chip.expected_counts(FLAT))],
                                 [-96, 32, 0])
                self.assertTrue(wait_raw(device, want))
                write_attr(device / "in_accel_scale", "0.004785")
                try:
                    self.assertTrue(wait_raw(device, self.chip.expected_counts(FLAT, 3, moved)))
                finally:
                    write_attr(device / "in_accel_scale", "0.000598")
                # The driver refuses while its buffer runs (write_raw claims
                # direct mode); reading works.
                with Buffer(device) as buffer:
                    buffer.read(2)
                    self.assertEqual(errname(write_errno(device / "in_accel_x_calibbias", trim[0])),
                                     "EBUSY")
                    self.assertEqual(calibbias(device), moved)
        finally:
            for axis, value in zip("xyz", trim):
                write_attr(device / f"in_accel_{axis}_calibbias", value)
        # The probe resets the chip: a rebind brings the trim back.
        for axis, value in zip("xyz", moved):
            write_attr(device / f"in_accel_{axis}_calibbias", value)
        self.chip.unbind_driver()
        self.device = self.chip.bind_driver()
        self.assertEqual(calibbias(self.device), trim)

    def test_raw_reads_and_scale_writes_are_busy_while_the_buffer_runs(self):
        with Buffer(self.device) as buffer:
            buffer.read(5)
            self.assertEqual(errname(read_errno(self.device / "in_accel_x_raw")), "EBUSY")
            self.assertEqual(errname(write_errno(self.device / "in_accel_scale", "0.001196")), "EBUSY")
        self.assertEqual(len(raw(self.device)), 3)  # readable again once it stops

    def test_bad_scale_writes_are_invalid_and_change_nothing(self):
        scale = self.device / "in_accel_scale"
        for bad in ("0.5", "1", "0.000600", "abc"):
            self.assertEqual(errname(write_errno(scale, bad)), "EINVAL", bad)
        self.assertEqual(read_attr(scale), "0.000598")
        # A listed value is accepted and changes the chip's full scale.
        with quiet(self.chip):
            write_attr(scale, "0.001196")
            try:
                self.assertEqual(read_attr(scale), "0.001196")
                self.assertTrue(wait_raw(self.device, self.chip.expected_counts(FLAT, full_scale=1)))
            finally:
                write_attr(scale, "0.000598")

    def test_sampling_frequency_is_normalised_or_refused(self):
        with rate(self.device, 300) as hz:
            self.assertEqual(hz, 333)  # divider = 1000 / 300 - 1 = 2
            for bad in (3, 1001, "fast"):
                self.assertEqual(errname(write_errno(self.device / "sampling_frequency", bad)), "EINVAL", bad)

    def test_buffer_loses_no_sample(self):
        for hz in (50, 500):
            with self.subTest(hz=hz), rate(self.device, hz) as actual:
                self.assertEqual(actual, hz)
                self.check_no_loss(hz)

    def check_no_loss(self, hz):
        overflows = self.chip.counter("overflows")
        write_attr(PARAMS / "gyro_counter", 1)
        try:
            count = 3 * hz  # three seconds of guest time
            with Buffer(self.device, length=4 * hz) as buffer:
                records = buffer.read(count)
        finally:
            write_attr(PARAMS / "gyro_counter", 0)
        numbers = [r[3] & 0xFFFF for r in records]
        gaps = [(b - a) & 0xFFFF for a, b in zip(numbers, numbers[1:])]
        self.assertEqual(gaps, [1] * (count - 1), "samples lost between chip and reader")
        self.assertEqual(self.chip.counter("overflows"), overflows)
        steps = [b[6] - a[6] for a, b in zip(records, records[1:])]
        self.assertAlmostEqual(statistics.median(steps), 1e9 / hz, delta=0.1e9 / hz)
        self.assertNotIn("fifo overflow reset", run("dmesg").stdout)

    def test_driver_unbinds_and_binds_again(self):
        name = self.device.name
        self.chip.unbind_driver()
        self.assertEqual(read_errno(self.device / "name"), errno.ENOENT)
        again = self.chip.bind_driver()
        self.assertEqual(again.name, name)
        self.assertEqual(read_attr(again / "trigger" / "current_trigger"), "mpu6050-dev0")
        self.assertTrue(re.fullmatch(r"iio:device\d+", again.name))
