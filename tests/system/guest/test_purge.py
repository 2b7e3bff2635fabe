# SPDX-License-Identifier: LGPL-2.1-or-later
"""apt purge (the second boot, last): the packages go, with what they made
at run time (the store and its history, the units' links, the runtime
directory), and the file list is again what it was before the first
install (test_install recorded it), less what the package managers rightly
keep and what the tests themselves added (system.FILE_LIST_IGNORED).  The
system users and groups stay, as Debian policy advises: files may still
belong to them."""
import json
import os
import unittest
from pathlib import Path

import system as s


class Purge(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()

    def test_1_purge_removes_the_packages_and_what_they_made(self):
        s.purge()
        for name in s.PACKAGES:
            proc = s.run("dpkg-query", "-W", "-f=${Status}", name, check=False)
            self.assertNotIn("ok installed", proc.stdout, name)
            self.assertNotIn("config-files", proc.stdout, name)
        for path in (s.CONF_DIR, Path("/run/accelcal"), Path("/usr/sbin/accelcald"),
                     Path("/lib/systemd/system/accelcald.service"),
                     Path("/etc/systemd/system/sockets.target.wants/accelcald.socket")):
            self.assertFalse(os.path.lexists(path), f"{path} is still there after apt purge")
        self.assertEqual(s.is_active(s.SERVICE), "inactive")
        self.assertEqual(s.is_active(s.SOCKET_UNIT), "inactive")
        s.uid("accelcald")  # the users stay
        s.gid("accelcal")

    def test_2_the_file_list_is_as_before_the_install(self):
        if s.testbed():  # autopkgtest installed the packages before any test ran
            self.assertFalse(s.installed())
            return
        before = json.loads(s.FILE_LIST_BEFORE.read_text())
        after = s.file_list(before["directories"])
        self.assertEqual(sorted(set(after) - set(before["files"])), [], "left behind by the packages")
        self.assertEqual(sorted(set(before["files"]) - set(after)), [], "removed by the packages")
