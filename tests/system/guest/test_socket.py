# SPDX-License-Identifier: LGPL-2.1-or-later
"""Socket activation: with accelcald stopped, a client in group accelcal
connects and gets readings (systemd starts the daemon); a user outside the
group is refused, with a clear error from the C library and the Python
module."""
import errno
import unittest

import rig_test
import system as s

READER = "reader"      # in group accelcal
STRANGER = "stranger"  # in no group of accelcal's

C_CLIENT = """
import ctypes, os, sys
lib = ctypes.CDLL("libaccelcal.so.0", use_errno=True)
lib.accelcal_client_new.restype = ctypes.c_void_p
lib.accelcal_client_new.argtypes = [ctypes.c_char_p]
lib.accelcal_client_connect.argtypes = [ctypes.c_void_p, ctypes.c_int]
lib.accelcal_client_set_reconnect.argtypes = [ctypes.c_void_p, ctypes.c_int]
lib.accelcal_client_free.argtypes = [ctypes.c_void_p]
client = lib.accelcal_client_new(None)
lib.accelcal_client_set_reconnect(client, 0)
code = lib.accelcal_client_connect(client, 60000)
lib.accelcal_client_free(client)
print(code)
"""

PY_CLIENT = """
import accelcal
try:
    accelcal.Client(reconnect=False).connect(timeout=60)
except OSError as e:
    print(type(e).__name__, e.errno, e)
"""


class SocketActivation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s.ensure_installed()
        rig_test.device()
        s.add_user(READER, "accelcal")
        s.add_user(STRANGER)

    def test_1_a_reader_starts_the_stopped_service_and_gets_readings(self):
        s.systemctl("stop", s.SERVICE, check=True)
        self.assertEqual(s.is_active(s.SERVICE), "inactive")
        self.assertEqual(s.is_active(s.SOCKET_UNIT), "active")
        try:
            values = s.readings(5, user=READER)
        except AssertionError as e:
            seen = [s.run(*cmd, check=False).stdout for cmd in (
                ("ls", "-la", "/run/accelcal"), ("id", READER), ("runuser", "-u", READER, "--", "id"),
                ("systemctl", "status", "--no-pager", s.SOCKET_UNIT, s.SERVICE))]
            raise AssertionError("\n".join([str(e), *seen])) from None
        self.assertEqual(len(values), 5)
        self.assertEqual(s.is_active(s.SERVICE), "active", "the connection started accelcald")

    def test_2_the_c_library_tells_a_stranger_permission_denied(self):
        out = s.run("python3", "-c", C_CLIENT, user=STRANGER).stdout.strip()
        self.assertEqual(int(out), -errno.EACCES)

    def test_3_the_python_module_tells_a_stranger_permission_denied(self):
        out = s.run("python3", "-c", PY_CLIENT, user=STRANGER).stdout.strip()
        self.assertTrue(out.startswith(f"PermissionError {errno.EACCES} "), out)
        self.assertIn("accelcal", out, "the error names the group to join (or the socket)")
