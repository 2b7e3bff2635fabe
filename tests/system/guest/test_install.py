# SPDX-License-Identifier: LGPL-2.1-or-later
"""apt install of the packages on the booted system: the users and groups,
the directories with their documented owners and modes, the units enabled.

What the rig installs first is this run's packages under a lower version
(system.OLDER): test_upgrade later upgrades to this run's own, which is the
reinstall that must change nothing, and test_purge compares the file list
after a purge with the one recorded here before the install."""
import json
import unittest
from pathlib import Path

import system as s

class Install(unittest.TestCase):
    def test_1_apt_installs_the_packages_built_in_this_run(self):
        if not s.testbed():  # there autopkgtest installed them
            self.assertFalse(s.installed(), "accelcal is installed before the test installs it")
            older = s.older_debs()
            directories = s.package_directories(older)
            s.FILE_LIST_BEFORE.write_text(json.dumps(
                {"directories": directories, "files": s.file_list(directories)}))
            s.apt_install(*older)
            self.assertEqual(s.installed_version(), s.version_of(s.deb_files()[0]) + s.OLDER)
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
