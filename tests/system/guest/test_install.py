# SPDX-License-Identifier: LGPL-2.1-or-later
"""apt install of the packages on the booted system: the users and groups,
the directories with their documented owners and modes, the units enabled,
and a reinstall and dpkg-reconfigure that change nothing."""
import os
import unittest
from pathlib import Path

import system as s

# What a reinstall must leave alone, besides the packages' own files.
WATCHED = [s.CONF_DIR, Path("/etc/systemd/system"), Path("/run/accelcal")]


def accounts() -> list:
    lines = []
    for database in ("/etc/passwd", "/etc/group"):
        lines += [line for line in Path(database).read_text().splitlines()
                  if line.split(":")[0] in ("accelcald", "accelcal")]
    return lines


def unit_states() -> dict:
    return {unit: (s.systemctl("is-enabled", unit), s.is_active(unit))
            for unit in (s.SERVICE, s.SOCKET_UNIT)}


def package_files() -> list:
    listed = s.run("dpkg", "-L", *s.PACKAGES).stdout.split()
    return [Path(p) for p in listed if os.path.lexists(p) and not Path(p).is_dir()]


class Install(unittest.TestCase):
    def test_1_apt_installs_the_packages_built_in_this_run(self):
        if not s.testbed():  # there autopkgtest installed them
            self.assertFalse(s.installed(), "accelcal is installed before the test installs it")
            s.apt_install(*s.debs())
        for name in s.PACKAGES:
            status = s.run("dpkg-query", "-W", "-f=${Status}", name).stdout
            self.assertEqual(status, "install ok installed", name)

    def test_2_users_and_groups_exist_as_sysusers_declares(self):
        daemon = s.run("getent", "passwd", "accelcald").stdout.strip().split(":")
        self.assertLess(int(daemon[2]), 1000, "accelcald is a system user")
        self.assertEqual(daemon[3], str(s.gid("accelcald")), "its primary group is accelcald")
        self.assertIn(daemon[6], ("/usr/sbin/nologin", "/sbin/nologin"))
        self.assertLess(s.gid("accelcal"), 1000, "accelcal is a system group")
        self.assertEqual(s.run("getent", "group", "accelcal").stdout.strip().split(":")[3], "",
                         "the readers' group has no members until the administrator adds them")

    def test_3_directories_have_the_documented_owners_and_modes(self):
        expected = {
            s.CONF_DIR: ("root", "root", 0o755),
            s.STORE_DIR: ("accelcald", "accelcald", 0o755),
            s.CONF_DIR / "accelcald.conf": ("root", "root", 0o644),
            Path("/run/accelcal"): ("accelcald", "accelcald", 0o755),
            s.SOCKET: ("root", "accelcal", 0o660),
        }
        for path, (user, group, mode) in expected.items():
            st = path.stat()
            self.assertEqual((st.st_uid, st.st_gid, st.st_mode & 0o7777),
                             (s.uid(user), s.gid(group), mode), str(path))

    def test_4_the_socket_listens_and_the_service_waits_for_the_sensor(self):
        self.assertEqual(s.systemctl("is-enabled", s.SOCKET_UNIT), "enabled")
        self.assertEqual(s.is_active(s.SOCKET_UNIT), "active")
        # Enabled through its socket (Also=); started by udev, not by apt.
        self.assertIn(s.systemctl("is-enabled", s.SERVICE), ("enabled", "indirect"))
        self.assertEqual(s.is_active(s.SERVICE), "inactive")

    def test_5_reinstall_and_reconfigure_change_nothing(self):
        before = (accounts(), unit_states(), s.tree_state(*WATCHED),
                  {str(p): p.read_bytes() for p in package_files()})
        if s.testbed():
            s.apt_install("--reinstall", *s.debs())
        else:  # apt's own run is test_1's; dpkg alone is quicker under emulation
            s.run("dpkg", "-i", *map(str, s.debs()))
        s.run("dpkg-reconfigure", "-fnoninteractive", "accelcal",
              env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))
        after = (accounts(), unit_states(), s.tree_state(*WATCHED),
                 {str(p): p.read_bytes() for p in package_files()})
        for what, b, a in zip(("accounts", "units", "/etc and /run", "package files"), before, after):
            if isinstance(b, dict):
                changed = sorted(k for k in b.keys() | a.keys() if b.get(k) != a.get(k))
                self.assertEqual(changed, [], f"a reinstall changed the {what}")
            self.assertEqual(b, a, f"a reinstall changed the {what}")
