# SPDX-License-Identifier: LGPL-2.1-or-later
"""The upgrade (the first boot, last): from the earlier version that
test_install installed and test_calibrate calibrated with (this run's
packages under a lower version, system.OLDER) to this run's packages.  The
calibration is kept and applies at once in the restarted daemon; and since
both versions' files are the same bytes, the upgrade is also the reinstall
that must change nothing else: the accounts, the units' states, /etc and
/run, the packages' files.  A dpkg-reconfigure after it changes nothing
either.  (An upgrade from a release whose store layout differs is
tests/packaging/test_upgrade.py's.)"""
import os
import time
import unittest
from pathlib import Path

import rig_test
import system as s
from chip import norm

G = 9.80665
# What a reinstall must leave alone, besides the packages' own files.
WATCHED = [s.CONF_DIR, Path("/etc/systemd/system"), Path("/run/accelcal")]


def state() -> tuple:
    return (s.accounts(), s.unit_states(), s.tree_state(*WATCHED),
            {str(p): p.read_bytes() for p in s.package_files()})


class Upgrade(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()
        if s.testbed():  # autopkgtest installed this version: go down first
            s.run("dpkg", "-i", *map(str, s.older_debs()))
        rig_test.device()
        s.wait_state("streaming")

    def assert_unchanged(self, before, after, by: str):
        for what, b, a in zip(("accounts", "units", "/etc and /run", "package files"),
                              before, after):
            if isinstance(b, dict):
                changed = {k: (b.get(k), a.get(k)) for k in sorted(b.keys() | a.keys())
                           if b.get(k) != a.get(k)}
                self.assertEqual(changed, {}, f"{by} changed the {what} (before, after)")
            self.assertEqual(b, a, f"{by} changed the {what}")

    def test_1_the_upgrade_keeps_the_calibration_and_changes_nothing_else(self):
        current = s.deb_files()
        self.assertEqual(s.installed_version(), s.version_of(current[0]) + s.OLDER)
        self.assertTrue(s.bus_get(s.SENSOR, "Calibrated"), "no calibration to keep")
        calibration = (s.bus_get(s.SENSOR, "CalibrationId"),
                       (s.STORE_DIR / "calibration.conf").read_bytes())
        pid, before = s.main_pid(), state()

        s.apt_install(*current)
        self.assertEqual(s.installed_version(), s.version_of(current[0]))
        # Restarted on the new binary (dh_installsystemd --restart-after-upgrade).
        s.wait_for(lambda: s.main_pid() not in (0, pid) and s.is_active(s.SERVICE) == "active",
                   "the upgrade to restart accelcald")
        s.wait_state("streaming")
        self.assertEqual((s.bus_get(s.SENSOR, "CalibrationId"),
                          (s.STORE_DIR / "calibration.conf").read_bytes()), calibration)
        rig_test.chip().set_accel([0, 0, 1])
        time.sleep(1)
        values = s.readings(20)
        self.assertAlmostEqual(sum(norm(r[1:]) for r in values) / len(values), G, delta=0.02)
        self.assert_unchanged(before, state(), "the upgrade")

    def test_2_dpkg_reconfigure_changes_nothing(self):
        before = state()
        s.run("dpkg-reconfigure", "-fnoninteractive", "accelcal",
              env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))
        self.assert_unchanged(before, state(), "dpkg-reconfigure")
