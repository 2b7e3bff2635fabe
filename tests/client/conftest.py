# SPDX-License-Identifier: LGPL-2.1-or-later
"""Fixtures of the client-library tests: the stream tests' stream-harness
(tests/stream/conftest.py, reused as is), accelcald on the emulated MPU6050
on a private bus (tests/support), and the Python module from the source tree."""
import importlib.util
import os
import subprocess
import sys
import tempfile
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, os.path.join(HERE, "..", "support"))

from sd_notify import NotifySocket  # noqa: E402
from session_bus import start_session_bus  # noqa: E402

_spec = importlib.util.spec_from_file_location("stream_conftest",
                                               os.path.join(HERE, "..", "stream", "conftest.py"))
stream_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(stream_conftest)
harness_factory = stream_conftest.harness_factory

# Bounds waits so that a broken daemon fails rather than hangs.
PATIENCE = 60


class Daemon:
    """accelcald on the emulated MPU6050 (the test runs under
    tests/emulator/emulated-mpu6050) with its socket at `path`; restartable."""

    def __init__(self, tmp, rate):
        self.tmp = tmp
        self.rate = rate
        self.bus, self.address = start_session_bus(tmp)
        self.path = os.path.join(tmp, "run", "readings.sock")
        self.config = os.path.join(tmp, "accelcald.conf")
        open(self.config, "w").close()
        self.proc = None
        self.starts = 0

    def start(self):
        self.starts += 1
        self.log = os.path.join(self.tmp, f"accelcald-{self.starts}.log")
        notify = NotifySocket(self.tmp) if self.starts == 1 else self.notify
        self.notify = notify
        before = len(notify.poll())
        with open(self.log, "wb") as log:
            self.proc = subprocess.Popen(
                [os.environ["ACCELCALD"], "--config", self.config, "--bus", self.address,
                 "--socket", self.path, "--rate", str(self.rate), "--calibration",
                 os.path.join(self.tmp, "calibration.conf"), "--log-level", "debug",
                 "--idle-timeout", "0"],
                stdout=log, stderr=log, env=dict(os.environ, NOTIFY_SOCKET=notify.path))
        deadline = time.monotonic() + PATIENCE
        while not any(m.get("READY") == "1" for m in notify.poll()[before:]):
            assert self.proc.poll() is None, open(self.log).read()
            assert time.monotonic() < deadline, "no READY=1:\n" + open(self.log).read()
            time.sleep(0.05)

    def stop(self):
        self.proc.terminate()
        assert self.proc.wait(timeout=20) == 0, open(self.log).read()

    def close(self):
        if self.proc and self.proc.poll() is None:
            self.stop()
        self.notify.close()
        self.bus.terminate()
        self.bus.wait(timeout=10)


@pytest.fixture(scope="module")
def daemon():
    with tempfile.TemporaryDirectory(prefix="accelcal-client-e2e.") as tmp:
        d = Daemon(tmp, 200)
        d.start()
        yield d
        d.close()
