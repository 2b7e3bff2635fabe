# SPDX-License-Identifier: LGPL-2.1-or-later
"""The package's udev rule with udevd on the real driver (issue 15).

In the guest: the users of conf/sysusers.conf in a private copy of the user
database (bound over /etc/passwd and /etc/group), systemd-udevd with exactly
the package's files in its directory (a tmpfs over /usr/lib/udev holding
rules.d/60-accelcal.rules and accelcal-iio-permissions, as the package
installs them), then the driver bound: the rule runs on the real "add"
uevent.  Then

* /dev/iio:deviceN is root:accelcald 0660;
* a member of accelcal (the readers' group) can open no attribute of the
  device for writing and cannot open the device;
* the daemon's user can write exactly the attributes accelcald writes;
* the host-built accelcald, run as accelcald:accelcald with accelcal as its
  supplementary group (as accelcald.service runs it), streams."""
import grp
import json
import os
import pwd
import shutil
import socket
import subprocess
import sys
import unittest
from pathlib import Path

from chip import calibbias, find_device, run, wait_for
from daemon import ACCELCALD, RUNTIME, SOURCE_DIR, PrivateBus
import rig_test

CONF = SOURCE_DIR / "conf"
USERS = Path("/tmp/accelcal-users")
UDEV = Path("/usr/lib/udev")
NOBODY = 65534
# Run as another user: what it may open of the device (tests/support), from
# where that user can reach it (the clone may sit in a folder only root
# enters: /root is 0700).
sys.path.insert(0, str(SOURCE_DIR / "tests" / "support"))
from reachable import reachable  # noqa: E402

PROBE = reachable(SOURCE_DIR / "tests" / "support" / "open_probe.py")
WRITTEN = ["buffer/enable", "buffer/length", "buffer/watermark", "sampling_frequency",
           "trigger/current_trigger",
           # hardware offsets: the accelerometer's offset registers only
           "in_accel_x_calibbias", "in_accel_y_calibbias", "in_accel_z_calibbias"]


def as_user(uid, gid, groups):
    return ["setpriv", f"--reuid={uid}", f"--regid={gid}",
            "--groups=" + ",".join(map(str, groups)) if groups else "--clear-groups"]


class UdevTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # The user database, with accelcald and accelcal.
        root = USERS
        (root / "etc").mkdir(parents=True, exist_ok=True)
        for name in ("passwd", "group", "shadow", "gshadow"):
            if Path("/etc", name).exists():
                shutil.copy(Path("/etc", name), root / "etc" / name)
        run("systemd-sysusers", f"--root={root}", str(CONF / "sysusers.conf"))
        for name in ("passwd", "group"):
            run("mount", "--bind", str(root / "etc" / name), f"/etc/{name}")
        cls.daemon_uid = pwd.getpwnam("accelcald").pw_uid
        cls.daemon_gid = pwd.getpwnam("accelcald").pw_gid
        cls.readers = grp.getgrnam("accelcal").gr_gid

        # udevd with the package's rule and helper only, where it installs them.
        run("mount", "-t", "tmpfs", "tmpfs", str(UDEV))
        (UDEV / "rules.d").mkdir()
        shutil.copy(CONF / "60-accelcal.rules", UDEV / "rules.d" / "60-accelcal.rules")
        shutil.copy(CONF / "accelcal-iio-permissions", UDEV / "accelcal-iio-permissions")
        os.chmod(UDEV / "accelcal-iio-permissions", 0o755)
        if find_device():
            rig_test.chip().unbind_driver()
        cls.udevd = subprocess.Popen(["/lib/systemd/systemd-udevd", "--debug"],
                                     stdout=subprocess.DEVNULL,
                                     stderr=open("/tmp/udevd.log", "w"))
        wait_for(lambda: Path("/run/udev/control").exists(), "udevd's control socket", 30)
        cls.device = find_device() or rig_test.chip().bind_driver()
        # The guest runs chrooted into the host's /, where udevadm's client
        # commands refuse to act ("Running in chroot, ignoring request") and
        # settle would return at once; udevd itself does not care.
        subprocess.run(["udevadm", "settle", "--timeout=120"], check=True,
                       env=dict(os.environ, SYSTEMD_IGNORE_CHROOT="1"))
        cls.node = Path("/dev") / cls.device.name

    @classmethod
    def tearDownClass(cls):
        cls.udevd.terminate()
        cls.udevd.wait(timeout=20)
        run("umount", str(UDEV), check=False)
        for name in ("passwd", "group"):
            run("umount", f"/etc/{name}", check=False)

    def probe(self, uid, gid, groups):
        out = run(*as_user(uid, gid, groups), sys.executable, str(PROBE), str(self.device),
                  str(self.node))
        return json.loads(out.stdout)

    def expected_writable(self):
        paths = [p for p in WRITTEN if (self.device / p).is_file()]
        paths += [str(p.relative_to(self.device))
                  for p in (self.device / "scan_elements").glob("*_en")]
        return sorted(paths)

    def test_01_the_device_node_is_the_daemon_group_s(self):
        st = self.node.stat()
        self.assertEqual((st.st_uid, st.st_gid), (0, self.daemon_gid),
                         Path("/tmp/udevd.log").read_text())
        self.assertEqual(st.st_mode & 0o777, 0o660)

    def test_02_a_reader_can_write_no_attribute_and_not_open_the_device(self):
        seen = self.probe(NOBODY, NOBODY, [self.readers])
        self.assertEqual(seen["writable"], [])
        self.assertEqual(seen["node"], {"r": "Permission denied", "rw": "Permission denied"})

    def test_03_the_daemon_user_can_write_exactly_what_the_daemon_writes(self):
        seen = self.probe(self.daemon_uid, self.daemon_gid, [self.readers])
        self.assertEqual(seen["writable"], self.expected_writable(),
                         "\n".join(l for l in Path("/tmp/udevd.log").read_text().splitlines()
                                   if "accelcal" in l or "iio" in l)[-6000:])
        self.assertEqual(seen["node"]["rw"], "ok")

    def test_04_accelcald_streams_as_its_own_user(self):
        RUNTIME.mkdir(parents=True, exist_ok=True)
        work = RUNTIME / "udev"
        work.mkdir(exist_ok=True)
        os.chown(work, self.daemon_uid, self.daemon_gid)
        config = work / "accelcald.conf"
        config.write_text("[accelcald]\nhardware-offsets = true\n")
        # A store saved with hardware offsets, and a chip just reset: the
        # daemon restores the registers as its own user.
        trim = rig_test.chip().trim()
        written = [trim[0] - 12, trim[1] + 4, trim[2]]
        store = work / "calibration.conf"
        store.write_text(
            "[calibration]\nformat = accelcal-calibration/1\n"
            "id = 0123456789abcdef0123456789abcdef\ndevice = mpu6050\n"
            "created = 2026-12-12T10:37:01.123456Z\nmethod = gauss-newton/9\n"
            "scale = 0.000598\ngravity = 9.80665\n"
            "S.row0 = 1 0 0\nS.row1 = 0 1 0\nS.row2 = 0 0 1\nO = 0.001 0.002 0.003\n"
            "\n[hardware-offsets]\nfactory = %s\nwritten = %s\n"
            % (" ".join(map(str, trim)), " ".join(map(str, written))))
        self.assertEqual(calibbias(self.device), trim)
        bus = PrivateBus()
        os.chmod(bus.address.removeprefix("unix:path="), 0o777)
        sock = work / "readings.sock"
        log = work / "accelcald.log"
        with open(log, "w") as out:
            process = subprocess.Popen(
                as_user(self.daemon_uid, self.daemon_gid, [self.readers]) +
                [str(ACCELCALD), "--config", str(config), "--bus", bus.address,
                 "--socket", str(sock), "--calibration", str(work / "calibration.conf"),
                 "--gravity", "9.80665"], stdout=out, stderr=subprocess.STDOUT)
        try:
            wait_for(lambda: "Ready: Streaming" in log.read_text() or process.poll() is not None,
                     "accelcald to stream", 60)
            self.assertIsNone(process.poll(), log.read_text())
            self.assertEqual(sock.stat().st_gid, self.readers)
            client = socket.socket(socket.AF_UNIX)
            client.settimeout(20)
            client.connect(str(sock))
            reader = client.makefile()
            hello, first = reader.readline(), reader.readline()
            client.close()
            self.assertIn('"HELLO"', hello)
            self.assertIn('"ACCEL"', first)
            self.assertNotIn("Permission denied", log.read_text(), log.read_text())
            self.assertEqual(calibbias(self.device), written, log.read_text())
        finally:
            process.terminate()
            process.wait(timeout=20)
            bus.close()
            for axis, value in zip("xyz", trim):
                (self.device / f"in_accel_{axis}_calibbias").write_text(f"{value}\n")
