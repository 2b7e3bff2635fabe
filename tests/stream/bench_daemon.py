# SPDX-License-Identifier: LGPL-2.1-or-later
"""Benchmark of the real accelcald: run under tests/emulator/emulated-mpu6050
--rate R; starts a private dbus-daemon and accelcald at R Hz, then
stream-bench --connect measures accelcald's CPU and RSS with N clients.

    emulated-mpu6050 --rate 1000 -- python3 bench_daemon.py ACCELCALD STREAM_BENCH RATE CLIENTS SECONDS
"""
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from session_bus import start_session_bus  # noqa: E402


def main(accelcald, bench, rate, clients, seconds):
    with tempfile.TemporaryDirectory(prefix="accelcal-bench.") as tmp:
        bus, address = start_session_bus(tmp)
        path = os.path.join(tmp, "readings.sock")
        config = os.path.join(tmp, "accelcald.conf")
        open(config, "w").close()
        daemon = subprocess.Popen([accelcald, "--config", config, "--bus", address,
                                   "--socket", path, "--rate", rate, "--log-level", "warning",
                                   "--calibration", os.path.join(tmp, "calibration.conf")])
        try:
            deadline = time.monotonic() + 60
            while not os.path.exists(path):
                if daemon.poll() is not None or time.monotonic() > deadline:
                    return 1
                time.sleep(0.05)
            time.sleep(1)  # past start-up
            return subprocess.call([bench, "--connect", path, "--pid", str(daemon.pid),
                                    "--clients", clients, "--seconds", seconds])
        finally:
            daemon.terminate()
            daemon.wait(timeout=20)
            bus.terminate()
            bus.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
