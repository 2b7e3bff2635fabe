# SPDX-License-Identifier: LGPL-2.1-or-later
"""The driver finds the chip, udev hands the device to group accelcald and
starts accelcald.service, which becomes active through READY=1; the
sensor going away and coming back."""
import unittest
from pathlib import Path

import rig_test
import system as s
from chip import find_device


class Hotplug(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()

    def test_1_loading_the_chip_creates_the_device_for_group_accelcald(self):
        self.assertEqual(s.is_active(s.SERVICE), "inactive", "accelcald ran before the sensor appeared")
        rig_test.chip()
        s.run("udevadm", "settle", "--timeout=120")
        node = Path("/dev/iio:device0")
        st = node.stat()
        self.assertEqual((st.st_uid, st.st_gid, st.st_mode & 0o777), (0, s.gid("accelcald"), 0o660))
        enable = find_device() / "buffer" / "enable"
        self.assertEqual(enable.stat().st_gid, s.gid("accelcald"))
        self.assertTrue(enable.stat().st_mode & 0o020, "buffer/enable is writable by group accelcald")
        scale = find_device() / "in_accel_scale"
        self.assertNotEqual(scale.stat().st_gid, s.gid("accelcald"), "the full scale stays root's")

    def test_2_udev_starts_the_service_which_reports_ready(self):
        s.wait_for(lambda: s.is_active(s.SERVICE) in ("active", "failed"), "accelcald.service to start")
        self.assertEqual(s.is_active(s.SERVICE), "active")
        # Type=notify: "active" only after READY=1.
        self.assertEqual(s.unit_property(s.SERVICE, "Type"), "notify")
        self.assertEqual(s.unit_property(s.SERVICE, "NRestarts"), "0")
        s.wait_state("streaming")
        self.assertEqual(len(s.readings(5)), 5)

    def test_3_unloading_gives_no_device_and_the_service_stays_up(self):
        pid = s.main_pid()
        rig_test.chip().unbind_driver()
        s.wait_state("no-device")
        self.assertEqual(s.is_active(s.SERVICE), "active")
        self.assertEqual(s.main_pid(), pid, "accelcald was restarted, not kept up")

    def test_4_loading_again_resumes_streaming(self):
        rig_test.chip().bind_driver()
        s.wait_state("streaming")
        seqs = [r[0] for r in s.readings(5)]
        self.assertEqual(seqs, sorted(seqs))
        self.assertEqual(s.unit_property(s.SERVICE, "NRestarts"), "0")
