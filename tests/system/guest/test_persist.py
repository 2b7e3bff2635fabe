# SPDX-License-Identifier: LGPL-2.1-or-later
"""The second boot, on the disk of the first (tests/system/system-tests.sh):
the calibration saved before the reboot applies from the first reading;
then a corrupted store: the service still starts, says what is wrong, and
serves uncalibrated readings (docs/configuration.md, "Checks at load")."""
import json
import unittest

import rig_test
import system as s
from chip import norm

G = 9.80665


class Persistence(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not s.installed():
            raise AssertionError("accelcal is not installed: this boot must follow the first, on its disk")
        rig_test.chip().set_accel([0, 0, 1])
        rig_test.device()
        s.wait_for(lambda: s.is_active(s.SERVICE) == "active", "udev to start accelcald.service")
        s.wait_state("streaming")

    def test_1_the_calibration_applies_from_the_first_reading(self):
        self.assertTrue(s.bus_get(s.SENSOR, "Calibrated"))
        first = s.readings(3)
        for reading in first:
            self.assertAlmostEqual(norm(reading[1:]), G, delta=0.03, msg=f"reading {reading}")

    def test_2_a_corrupted_store_is_reported_and_readings_are_served(self):
        store = s.STORE_DIR / "calibration.conf"
        s.systemctl("stop", s.SERVICE, check=True)
        store.write_text(store.read_text()[:40] + "\nS.row1 = 1 2\n\x00garbage\n")
        s.systemctl("start", s.SERVICE, check=True)
        s.wait_state("streaming")
        self.assertEqual(s.is_active(s.SERVICE), "active")
        self.assertFalse(s.bus_get(s.SENSOR, "Calibrated"))
        error = s.bus_get(s.SENSOR, "CalibrationError")
        self.assertIn("calibration.conf", error)
        self.assertEqual(len(s.readings(5)), 5)
        log = s.run("journalctl", "-u", s.SERVICE, "-b", "-p", "warning", "-o", "json",
                    "--no-pager").stdout
        messages = [json.loads(line)["MESSAGE"] for line in log.splitlines() if line.strip()]
        self.assertTrue(any("calibration.conf" in str(m) for m in messages), messages)
