# SPDX-License-Identifier: LGPL-2.1-or-later
"""The watchdog (the first boot, after test_calibrate): a daemon that stops
answering, here SIGSTOPped, is killed by systemd once WatchdogSec passes
without a WATCHDOG=1, and restarted (Restart=on-failure); the restarted
daemon serves the same calibration, untouched on disk."""
import json
import os
import signal
import time
import unittest

import rig_test
import system as s
from chip import norm

G = 9.80665
# Beyond WatchdogSec: systemd's SIGABRT, the daemon's exit, RestartSec and
# the new start's READY=1, under software emulation on a loaded host.
MARGIN_S = 60


def watchdog_s() -> float:
    """The unit's WatchdogSec, as systemd has it (microseconds on the bus)."""
    out = s.run("busctl", "--system", "--json=short", "get-property", "org.freedesktop.systemd1",
                "/org/freedesktop/systemd1/unit/accelcald_2eservice",
                "org.freedesktop.systemd1.Service", "WatchdogUSec").stdout
    return json.loads(out)["data"] / 1e6


def restarts() -> int:
    return int(s.unit_property(s.SERVICE, "NRestarts") or 0)


class Watchdog(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()
        rig_test.device()
        s.wait_state("streaming")

    def test_a_stopped_daemon_is_restarted_within_watchdogsec_with_its_calibration(self):
        limit = watchdog_s()
        self.assertGreater(limit, 0, "accelcald.service has no WatchdogSec")
        store = s.STORE_DIR / "calibration.conf"
        saved = store.read_bytes()
        self.assertTrue(s.bus_get(s.SENSOR, "Calibrated"), "test_calibrate left no calibration")
        calibration_id = s.bus_get(s.SENSOR, "CalibrationId")
        pid, count = s.main_pid(), restarts()
        self.assertGreater(pid, 0)

        os.kill(pid, signal.SIGSTOP)
        stopped = time.monotonic()
        s.wait_for(lambda: s.main_pid() not in (0, pid) and s.is_active(s.SERVICE) == "active",
                   "systemd to restart the stopped accelcald", limit + MARGIN_S)
        took = time.monotonic() - stopped
        print(f"    restarted {took:.1f} s after SIGSTOP (WatchdogSec {limit:g} s)", flush=True)
        # Not sooner than the watchdog allows (nothing else killed it), and
        # within it plus the margin.
        self.assertGreaterEqual(took, limit * 0.9)
        self.assertLessEqual(took, limit + MARGIN_S)
        self.assertEqual(restarts(), count + 1)
        journal = s.run("journalctl", "-u", s.SERVICE, "-b", "--no-pager", "-o", "cat").stdout
        self.assertIn("Watchdog timeout", journal, "systemd said why it killed accelcald")

        s.wait_state("streaming")
        self.assertEqual(store.read_bytes(), saved, "the store changed across the restart")
        self.assertTrue(s.bus_get(s.SENSOR, "Calibrated"))
        self.assertEqual(s.bus_get(s.SENSOR, "CalibrationId"), calibration_id)
        rig_test.chip().set_accel([0, 0, 1])
        time.sleep(1)
        values = s.readings(20)
        self.assertAlmostEqual(sum(norm(r[1:]) for r in values) / len(values), G, delta=0.02)
