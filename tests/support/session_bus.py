# SPDX-License-Identifier: LGPL-2.1-or-later
"""A private dbus-daemon for the benchmarks and tests that need a bus to
start accelcald on but no D-Bus client library (the bus tests' PrivateBus,
in tests/bus/accelcal_bus.py, also gives them a client)."""
import os
import subprocess


def start_session_bus(directory):
    """Starts dbus-daemon with its socket in `directory`: (process, address).
    The caller terminates the process."""
    bus = subprocess.Popen(["dbus-daemon", "--session", "--nofork", "--nosyslog",
                            "--address=unix:path=" + os.path.join(directory, "bus.sock"),
                            "--print-address=1"], stdout=subprocess.PIPE)
    address = bus.stdout.readline().decode().strip()
    if not address:
        bus.kill()
        bus.wait()
        raise RuntimeError("dbus-daemon did not start")
    return bus, address
