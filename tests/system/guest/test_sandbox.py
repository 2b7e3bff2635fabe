# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald as systemd runs it: its own user, no capabilities, the
sensor readable, and nothing writable but its store directory (tried from
inside its sandbox: its mount namespace, its user and groups)."""
import errno
import re
import unittest
from pathlib import Path

import rig_test
import system as s

# Paths the daemon must not be able to write, and the one it must.
FORBIDDEN = ["/etc/accelcal/accelcald.conf", "/etc/accelcal/probe", "/etc/probe",
             "/usr/lib/probe", "/var/lib/probe", "/root/probe", "/home/probe"]


def status_field(pid: int, name: str) -> str:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(name + ":"):
            return line.split(":", 1)[1].strip()
    raise AssertionError(f"no {name} in /proc/{pid}/status")


def try_write_inside(pid: int, path: str) -> int:
    """errno of creating or appending to `path` from inside the daemon's
    mount namespace, as its user and groups: 0 if it worked."""
    probe = ("import errno, os, sys\n"
             "try:\n"
             "    os.close(os.open(sys.argv[1], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600))\n"
             "except OSError as e:\n"
             "    sys.exit(e.errno)\n")
    proc = s.run("nsenter", f"--target={pid}", "--mount", "--", "setpriv",
                 f"--reuid={s.uid('accelcald')}", f"--regid={s.gid('accelcald')}",
                 f"--groups={s.gid('accelcal')}", "python3", "-c", probe, path, check=False)
    return proc.returncode


class Sandbox(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()
        rig_test.device()
        s.wait_for(lambda: s.is_active(s.SERVICE) == "active", "accelcald.service active")
        s.wait_state("streaming")

    def test_1_runs_as_accelcald_without_capabilities(self):
        pid = s.main_pid()
        self.assertEqual(status_field(pid, "Uid").split(), [str(s.uid("accelcald"))] * 4)
        self.assertEqual(status_field(pid, "Gid").split(), [str(s.gid("accelcald"))] * 4)
        # SupplementaryGroups=accelcal, beside its own group (initgroups).
        self.assertEqual(set(status_field(pid, "Groups").split()),
                         {str(s.gid("accelcald")), str(s.gid("accelcal"))})
        for caps in ("CapEff", "CapPrm", "CapBnd", "CapAmb"):
            self.assertEqual(int(status_field(pid, caps), 16), 0, caps)
        self.assertEqual(status_field(pid, "NoNewPrivs"), "1")
        self.assertEqual(status_field(pid, "Seccomp"), "2")

    def test_2_reads_the_sensor(self):
        values = s.readings(20)
        z = sum(r[3] for r in values) / len(values)
        self.assertGreater(z, 9.0, "the chip lies flat: about +1 g on z, uncalibrated")

    def test_3_can_write_only_its_store_directory(self):
        pid = s.main_pid()
        for path in FORBIDDEN:
            code = try_write_inside(pid, path)
            self.assertIn(code, (errno.EROFS, errno.EACCES, errno.EPERM, errno.ENOENT),
                          f"{path} is writable from accelcald's sandbox (status {code})")
        probe = s.STORE_DIR / ".system-rig-probe"
        self.assertEqual(try_write_inside(pid, str(probe)), 0, "the store directory is not writable")
        probe.unlink()

    def test_4_exposure_is_within_the_budget(self):
        out = s.run("systemd-analyze", "security", "--no-pager", s.SERVICE).stdout
        score = float(re.search(r"Overall exposure level for \S+: ([0-9.]+)", out).group(1))
        print(f"\n    systemd-analyze security {s.SERVICE}: {score}", flush=True)
        self.assertLessEqual(score, 2.0, out)
