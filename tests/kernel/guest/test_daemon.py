# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald and calib-wizard, host-built, on the real inv_mpu6050 driver and
the emulated chip.  Runs in the kernel rig's guest: rig_test.py test_daemon.

The tests are steps of one story and run in name order: find the device,
stream at 50 Hz, calibrate with hardware offsets on (the offset goes into the
chip's offset registers, which iio_readdev then sees corrected), live with
EBUSY and EINVAL, lose the driver and get it back (and the registers with
it), stream at 500 Hz, and Reset to the factory trim."""
import errno
import json
import random
import struct
import subprocess
import time
import unittest

import rig_test
from chip import (OFFSET_UNIT_COUNTS, calibbias, find_device, norm, read_attr, read_errno, run,
                  wait_for, write_attr, write_errno)
from daemon import SENSOR, WIZARD, Daemon, PrivateBus, PropertyWatch, Readings, run_wizard, settle, wizard_messages
from iio_buffer import Buffer

G = 9.80665
SCALE = 0.000598
MILLI_G = G / 1000
HELD_OUT_LIMIT_MG = 2.5
# Every accelcald of the story moves the offset into the chip (issue 18).
HARDWARE_OFFSETS = ("--hardware-offsets", "true")


def readdev_means(g_vector, chip, samples=100):
    """Mean raw counts of the accelerometer as iio_readdev, a program that
    never heard of accelcal, reads them with the chip held at g_vector."""
    chip.set_accel(g_vector)
    out = subprocess.run(["iio_readdev", "-u", "local:", "-T", "5000", "-b", "10", "-s",
                          str(samples), "mpu6050", "accel_x", "accel_y", "accel_z"],
                         capture_output=True, check=True).stdout
    records = [struct.unpack_from(">hhh", out, 6 * i) for i in range(len(out) // 6)]
    assert len(records) == samples, len(out)
    return [sum(r[i] for r in records) / samples for i in range(3)]


class DaemonTest(unittest.TestCase):
    bus = None
    daemon = None

    @classmethod
    def setUpClass(cls):
        cls.chip = rig_test.chip()
        cls.bus = PrivateBus()
        cls.daemon = Daemon(cls.bus, "--rate", "50", *HARDWARE_OFFSETS)

    @classmethod
    def tearDownClass(cls):
        if cls.daemon:
            cls.daemon.stop()
        if cls.bus:
            cls.bus.close()

    def restart(self, *flags):
        self.daemon.stop()
        type(self).daemon = Daemon(self.bus, *flags, *HARDWARE_OFFSETS)
        return self.daemon

    def check_lossless_stream(self, hz, count):
        overflows = self.chip.counter("overflows")
        readings = Readings(self.daemon.socket)
        try:
            self.assertEqual(readings.hello["rate_hz"], hz)
            batch = readings.accel(count)
        finally:
            readings.close()
        seqs = [r["seq"] for r in batch]
        self.assertEqual(seqs, list(range(seqs[0], seqs[0] + count)), "readings skipped")
        # The driver's timestamps: a sample lost anywhere (chip FIFO, kfifo,
        # libiio, the daemon) leaves a gap of at least two periods.
        period = 1e9 / hz
        steps = [b["t_ns"] - a["t_ns"] for a, b in zip(batch, batch[1:])]
        self.assertLess(max(steps), 1.5 * period, "a sample was lost")
        self.assertGreater(min(steps), 0.5 * period, "timestamps out of step")
        self.assertEqual(self.chip.counter("overflows"), overflows)
        self.assertNotIn("fifo overflow reset", run("dmesg").stdout)

    def test_01_finds_the_device_and_streams_through_the_trigger(self):
        d = self.daemon
        d.wait_state("streaming")
        self.assertEqual(d.get(SENSOR, "Device"), "mpu6050")
        self.assertEqual(d.get(SENSOR, "Scale"), SCALE)
        self.assertEqual(d.get(SENSOR, "SampleRate"), 50)
        device = find_device()
        self.assertEqual(read_attr(device / "buffer" / "enable"), "1")
        self.assertEqual(read_attr(device / "trigger" / "current_trigger"), "mpu6050-dev0")
        # Uncalibrated, the readings are counts x scale of the chip's output.
        self.chip.set_accel((0.0, 0.0, 1.0))
        settle(0.5)
        readings = Readings(d.socket)
        try:
            mean = readings.mean(25)
        finally:
            readings.close()
        want = [c * SCALE for c in self.chip.expected_counts((0.0, 0.0, 1.0))]
        for got, expected in zip(mean, want):
            self.assertAlmostEqual(got, expected, delta=2 * MILLI_G)

    def test_02_streams_50_hz_without_loss(self):
        self.daemon.wait_state("streaming")
        self.check_lossless_stream(50, 100)

    def test_02a_the_die_temperature_reaches_d_bus_and_the_socket(self):
        # The chip's TEMP_OUT through the real driver's accel + temp scan:
        # Sensor.Temperature and temp_c for a client that asks for it.
        d = self.daemon
        d.wait_state("streaming")
        before = self.chip.temperature()
        self.chip.set_temperature(41.5)
        try:
            d.wait(lambda: abs(d.get(SENSOR, "Temperature") - 41.5) < 0.05,
                   "Sensor.Temperature at 41.5 degC")
            readings = Readings(d.socket, {"cmd": "watch", "temp": True})
            try:
                self.assertIs(readings.hello["temperature"], True)
                self.assertIs(readings.next("WATCH")["temp"], True)
                temps = [r["temp_c"] for r in readings.accel(25)]
            finally:
                readings.close()
            for t in temps:
                self.assertAlmostEqual(t, 41.5, delta=0.05)
        finally:
            self.chip.set_temperature(before)

    def test_03_nine_pose_calibration_finds_the_true_S_and_O(self):
        d = self.daemon
        watch = PropertyWatch(self.bus, WIZARD)
        wizard = run_wizard(self.bus, "run", "--yes", "--json", "--poses", "9", "--seconds", "1",
                            "--g", str(G))
        # Hold the board as the wizard asks: the chip's true specific force
        # is the pose's direction (1 g).  Changes come from the monitor; a
        # quiet second also reads Pose, in case the monitor started late.
        asked = 0
        deadline = time.monotonic() + 150
        try:
            while wizard.poll() is None:
                if time.monotonic() > deadline:
                    wizard.kill()
                    out, _ = wizard.communicate()
                    self.fail(f"calib-wizard did not finish:\n{wizard_messages()}\n{out}\n{d.log_text()}")
                change = watch.get(timeout=1.0)
                if change is None:
                    pose = d.get(WIZARD, "Pose")
                elif change[0] == "Pose":
                    pose = change[1]
                else:
                    continue
                if pose and pose != asked:
                    _, _, direction = d.call(WIZARD, "DescribePose", "u", pose)
                    self.chip.set_accel(direction)
                    asked = pose
        finally:
            watch.close()
        out, _ = wizard.communicate()
        self.assertEqual(wizard.returncode, 0, f"calib-wizard failed: {wizard_messages()}\n{out}\n{d.log_text()}")
        result = json.loads(out[out.index("{"):])  # --json: one object, indented
        self.assertEqual(result["status"], "ok")
        self.assertTrue(result["saved"])
        self.assertTrue(d.get(SENSOR, "Calibrated"))

        # S S_true^-1 = I and O = O_true, S_true^-1 = gain * scale * 16384 / g.
        flat = d.get(SENSOR, "Matrix")
        s = [flat[0:3], flat[3:6], flat[6:9]]
        s_true_inverse, o_true = self.chip.truth(SCALE, G)
        product = [[sum(s[i][k] * s_true_inverse[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        for i in range(3):
            for j in range(3):
                self.assertAlmostEqual(product[i][j], 1.0 if i == j else 0.0, delta=1e-3, msg=f"S {s}")
        # The registers took the offset in steps of 2 units (16 counts);
        # Offset is the rest, at most half a step.
        trim = self.chip.trim()
        written = calibbias(find_device())
        self.assertNotEqual(written, trim)
        for got, w, t, want in zip(d.get(SENSOR, "Offset"), written, trim, o_true):
            self.assertEqual((w - t) % 2, 0, "bit 0 is the chip's")
            self.assertLessEqual(abs(got), OFFSET_UNIT_COUNTS * SCALE + 1e-9)
            in_chip = ((w & ~1) - (t & ~1)) * OFFSET_UNIT_COUNTS * SCALE
            self.assertAlmostEqual(got - in_chip, want, delta=0.5 * MILLI_G)
        with open(d.calibration) as f:
            store = f.read()
        self.assertIn("\n[hardware-offsets]\n", store)
        self.assertIn("\nfactory = %s\n" % " ".join(map(str, trim)), store)
        self.assertIn("\nwritten = %s\n" % " ".join(map(str, written)), store)

    def test_04_calibrated_readings_are_true_at_held_out_orientations(self):
        d = self.daemon
        self.assertTrue(d.get(SENSOR, "Calibrated"))
        rng = random.Random(8)
        errors = []
        readings = Readings(d.socket)
        try:
            for _ in range(6):
                v = [rng.gauss(0, 1) for _ in range(3)]
                direction = [x / norm(v) for x in v]
                self.chip.set_accel(direction)
                settle(0.3)
                readings.accel(30)  # drain what the socket queued meanwhile
                mean = readings.mean(25)
                error = norm([m - G * t for m, t in zip(mean, direction)]) / MILLI_G
                errors.append(error)
        finally:
            readings.close()
            self.chip.set_accel((0.0, 0.0, 1.0))
        print(f"held-out errors, mg: {', '.join(f'{e:.2f}' for e in errors)}")
        self.assertLess(max(errors), HELD_OUT_LIMIT_MG)

    def test_04a_iio_readdev_reads_offset_corrected_raw_values_at_1_g(self):
        written = calibbias(find_device())
        self.daemon.stop()  # the buffer is one reader's
        try:
            up = readdev_means((0.0, 0.0, 1.0), self.chip)
            down = readdev_means((0.0, 0.0, -1.0), self.chip)
        finally:
            self.chip.set_accel((0.0, 0.0, 1.0))
            d = self.restart("--rate", "50")
        # What the chip outputs with the registers accelcald wrote ...
        for got, want in zip(up, self.chip.expected_counts((0.0, 0.0, 1.0), registers=written)):
            self.assertAlmostEqual(got, want, delta=8)  # noise: 16 counts / sqrt(100)
        # ... which has no offset left: the zero-g output, the mean of +1 g
        # and -1 g, is within a register step and the fit's error of zero,
        # where the factory trim leaves the chip's 20-45 mg.
        zero_g = [(a + b) / 2 for a, b in zip(up, down)]
        before = [(a + b) / 2 for a, b in zip(self.chip.expected_counts((0.0, 0.0, 1.0)),
                                              self.chip.expected_counts((0.0, 0.0, -1.0)))]
        print(f"zero-g output, counts: {[round(v, 1) for v in zero_g]} (factory trim: {before})")
        for corrected, factory in zip(zero_g, before):
            self.assertLess(abs(corrected), 20)
            self.assertGreater(abs(factory), 300)
        d.wait_state("streaming")
        self.assertEqual(calibbias(find_device()), written)
        self.assertTrue(d.get(SENSOR, "Calibrated"))

    def test_05_raw_reads_by_others_are_busy_while_the_daemon_streams(self):
        d = self.daemon
        device = find_device()
        self.assertEqual(read_errno(device / "in_accel_x_raw"), errno.EBUSY)
        # The daemon never reads raw attributes while it streams.
        corrected, _, timestamp = d.call(SENSOR, "GetReading")
        self.assertGreater(timestamp, 0)
        self.assertAlmostEqual(norm(corrected), G, delta=3 * MILLI_G)

    def test_06_waits_out_a_buffer_held_by_another_process(self):
        self.daemon.stop()
        device = find_device()
        with Buffer(device) as other:
            other.read(2)
            d = Daemon(self.bus, "--rate", "50", *HARDWARE_OFFSETS)
            type(self).daemon = d
            # It tried, was refused, said so, and stays up to try again.
            d.wait(lambda: "busy" in d.log_text().lower(), "accelcald to report EBUSY")
            self.assertNotEqual(d.state(), "streaming")
            self.assertIsNone(d.process.poll(), "accelcald gave up")
        d.wait_state("streaming")
        readings = Readings(d.socket)
        try:
            readings.accel(10)
        finally:
            readings.close()

    def test_07_bad_scale_writes_fail_and_a_new_full_scale_invalidates_the_calibration(self):
        d = self.daemon
        device = find_device()
        scale = device / "in_accel_scale"
        self.assertEqual(write_errno(scale, "0.001196"), errno.EBUSY)  # while the daemon streams
        d.stop()
        self.assertEqual(write_errno(scale, "0.5"), errno.EINVAL)
        self.assertEqual(read_attr(scale), "0.000598")
        write_attr(scale, "0.001196")
        try:
            d = self.restart("--rate", "50")
            d.wait_state("streaming")
            self.assertEqual(d.get(SENSOR, "Scale"), 0.001196)
            self.assertFalse(d.get(SENSOR, "Calibrated"))
            self.assertIn("scale", d.get(SENSOR, "CalibrationError").lower())
        finally:
            d.stop()  # the scale is busy while anyone streams
            write_attr(scale, "0.000598")
        d = self.restart("--rate", "50")
        d.wait_state("streaming")
        self.assertTrue(d.get(SENSOR, "Calibrated"))

    def test_08_survives_rmmod_of_the_driver_and_recovers_on_modprobe(self):
        d = self.daemon
        d.wait_state("streaming")
        written = calibbias(find_device())
        readings = Readings(d.socket)
        try:
            readings.accel(5)
            self.chip.unbind_driver()
            d.wait_state("no-device")
            self.assertIsNone(d.process.poll(), "accelcald exited")
            device = self.chip.bind_driver()  # the probe resets the chip: the trim
            d.wait_state("streaming")
            self.assertTrue(d.get(SENSOR, "Calibrated"))
            wait_for(lambda: calibbias(device) == written, "the offset registers restored")
        finally:
            readings.close()
        readings = Readings(d.socket)
        try:
            batch = readings.accel(20)
        finally:
            readings.close()
        self.assertEqual(len(batch), 20)
        self.assertIsNone(d.process.poll())

    def test_09_streams_500_hz_without_loss(self):
        # Last: the one restart at 500 Hz needs no way back to 50 Hz.
        d = self.restart("--rate", "500")
        d.wait_state("streaming")
        self.assertEqual(d.get(SENSOR, "SampleRate"), 500)
        self.check_lossless_stream(500, 1000)

    def test_10_reset_puts_the_factory_trim_back(self):
        d = self.daemon
        d.wait_state("streaming")
        d.call(SENSOR, "Reset")
        self.assertEqual(calibbias(find_device()), self.chip.trim())
        self.assertFalse(d.get(SENSOR, "Calibrated"))
        d.wait_state("streaming")
        d.stop()
        up = readdev_means((0.0, 0.0, 1.0), self.chip)
        self.chip.set_accel((0.0, 0.0, 1.0))
        for got, want in zip(up, self.chip.expected_counts((0.0, 0.0, 1.0))):
            self.assertAlmostEqual(got, want, delta=8)
