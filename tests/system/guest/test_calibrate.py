# SPDX-License-Identifier: LGPL-2.1-or-later
"""Calibrating as a person: a user whom the documented polkit rule allows
runs `calib-wizard run --yes` while the board (the chip's parameters) turns
through the poses; the real polkitd on the system bus decides.  The
calibration lands in the store, readings are corrected at once, and with
hardware-offsets on the chip's offset registers hold the offset.  A user
the rule does not allow gets NotAuthorized and what to do.  The save is in
the journal with its MESSAGE_ID."""
import json
import time
import unittest
from pathlib import Path

import rig_test
import system as s
from chip import calibbias, norm

G = 9.80665
OPERATOR = "technician"  # in group accelcal, which the polkit rule allows
STRANGER = "stranger"
# The rule of docs/configuration.md, "Changing the calibration".
POLKIT_RULE = """polkit.addRule(function(action, subject) {
    if (action.id == "io.accelcal.calibrate" && subject.isInGroup("accelcal"))
        return polkit.Result.YES;
});
"""
SAVED_ID = "5f0e3b1c8a9d4e27b6c1d2a3f4e5b6c7"  # daemon/service/daemon.cpp
WIZARD_ARGS = ["run", "--yes", "--json", "--poses", "9", "--seconds", "1", "--g", str(G)]


def magnitude(count: int) -> float:
    values = s.readings(count)
    return sum(norm(r[1:]) for r in values) / count


class Calibrate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()
        cls.chip = rig_test.chip()
        rig_test.device()
        s.add_user(OPERATOR, "accelcal")
        s.add_user(STRANGER)
        Path("/etc/polkit-1/rules.d/50-accelcal.rules").write_text(POLKIT_RULE)
        conf = s.CONF_DIR / "accelcald.conf"
        conf.write_text(conf.read_text() + "\nhardware-offsets = true\n")
        s.systemctl("restart", s.SERVICE, check=True)
        s.wait_state("streaming")
        cls.chip.set_accel([0, 0, 1])

    def test_1_a_user_the_rule_does_not_allow_is_told_what_to_do(self):
        proc = s.run("calib-wizard", *WIZARD_ARGS, user=STRANGER, check=False)
        self.assertEqual(proc.returncode, 4, proc.stderr)
        self.assertIn("not authorized", proc.stderr)
        self.assertIn("io.accelcal.calibrate", proc.stderr, "names the polkit action to grant")
        self.assertFalse(s.bus_get(s.SENSOR, "Calibrated"))

    def test_2_an_allowed_user_calibrates_through_the_poses(self):
        before = magnitude(20)
        self.assertGreater(abs(before - G), 0.05, "uncalibrated readings are visibly off")
        trim = self.chip.trim()
        code, out, err = s.run_wizard_turning_the_board(self.chip, OPERATOR, WIZARD_ARGS)
        self.assertEqual(code, 0, f"calib-wizard failed:\n{out}\n{err}")
        result = json.loads(out[out.index("{"):])
        self.assertEqual((result["status"], result["saved"]), ("ok", True))

        store = s.STORE_DIR / "calibration.conf"
        st = store.stat()
        self.assertEqual((st.st_uid, st.st_gid), (s.uid("accelcald"), s.gid("accelcald")))
        self.assertTrue(s.bus_get(s.SENSOR, "Calibrated"))
        self.assertNotEqual(calibbias(rig_test.device()), trim,
                            "hardware-offsets: the offset registers were written")
        self.chip.set_accel([0, 0, 1])
        time.sleep(1)
        self.assertAlmostEqual(magnitude(20), G, delta=0.02)

    def test_3_the_journal_has_the_save_with_its_message_id(self):
        out = s.run("journalctl", "-u", s.SERVICE, "-o", "json", "--no-pager").stdout
        entries = [json.loads(line) for line in out.splitlines() if line.strip()]
        saved = [e for e in entries if e.get("MESSAGE_ID") == SAVED_ID]
        self.assertTrue(saved, "no journal entry with the save's MESSAGE_ID")
        self.assertEqual(saved[-1]["PRIORITY"], "5")  # notice
        self.assertTrue({"6", "5"} <= {e.get("PRIORITY") for e in entries}, "priorities kept")
