# SPDX-License-Identifier: LGPL-2.1-or-later
"""Benchmark of the real accelcald: run under tests/emulator/emulated-mpu6050
--rate R; starts a private dbus-daemon and accelcald at R Hz, then
stream-bench --connect measures accelcald's CPU and RSS with N clients.

    emulated-mpu6050 --rate 1000 -- python3 bench_daemon.py ACCELCALD STREAM_BENCH RATE CLIENTS SECONDS [calibrated]

With "calibrated" the daemon starts with the emulated sensor's true
calibration in its store, so that everything a calibrated daemon does per
sample (the correction, the drift watch) is in the figure.
"""
import json
import os
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from session_bus import start_session_bus  # noqa: E402


def write_true_calibration(path):
    with open(os.environ["ACCELCAL_EMU_TRUTH"]) as f:
        truth = json.load(f)
    rows = "".join("S.row%d = %s\n" % (i, " ".join(repr(v) for v in truth["S_true"][i]))
                   for i in range(3))
    with open(path, "w") as f:
        f.write("[calibration]\nformat = accelcal-calibration/1\nid = bench\n"
                "device = %s\ncreated = 2026-12-17T00:00:00.000000Z\nmethod = nine-position\n"
                "scale = %r\ngravity = %r\n%sO = %s\n"
                % (truth["device"], truth["scale"], truth["gravity"], rows,
                   " ".join(repr(v) for v in truth["O_true"])))


def hello(path):
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.settimeout(10)
        s.connect(path)
        return json.loads(s.makefile("rb").readline())


def main(accelcald, bench, rate, clients, seconds, calibrated=""):
    with tempfile.TemporaryDirectory(prefix="accelcal-bench.") as tmp:
        bus, address = start_session_bus(tmp)
        path = os.path.join(tmp, "readings.sock")
        config = os.path.join(tmp, "accelcald.conf")
        open(config, "w").close()
        store = os.path.join(tmp, "calibration.conf")
        if calibrated == "calibrated":
            write_true_calibration(store)
        daemon = subprocess.Popen([accelcald, "--config", config, "--bus", address,
                                   "--socket", path, "--rate", rate, "--log-level", "warning",
                                   "--calibration", store])
        try:
            deadline = time.monotonic() + 60
            while not os.path.exists(path):
                if daemon.poll() is not None or time.monotonic() > deadline:
                    return 1
                time.sleep(0.05)
            time.sleep(1)  # past start-up
            if calibrated == "calibrated" and not hello(path).get("calibrated"):
                print("the daemon did not apply the calibration", file=sys.stderr)
                return 1
            return subprocess.call([bench, "--connect", path, "--pid", str(daemon.pid),
                                    "--clients", clients, "--seconds", seconds])
        finally:
            daemon.terminate()
            daemon.wait(timeout=20)
            bus.terminate()
            bus.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
