# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald started for a stream test: its own session bus, READY=1
awaited, its log shown when it fails to start or to stop cleanly."""

import contextlib
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from sd_notify import NotifySocket  # noqa: E402
from session_bus import start_session_bus  # noqa: E402

PATIENCE = 60


@contextlib.contextmanager
def running_accelcald(tmp, args):
    """accelcald with `args` (and --bus, --config in tmp) until the block ends."""
    bus, address = start_session_bus(tmp)
    config = os.path.join(tmp, "accelcald.conf")
    open(config, "w").close()
    log = open(os.path.join(tmp, "accelcald.log"), "wb")
    # READY=1 comes once the socket listens and the sensor streams: the
    # socket file alone exists from bind(), before listen().
    notify = NotifySocket(tmp)
    proc = subprocess.Popen([os.environ["ACCELCALD"], "--config", config, "--bus", address] + args,
                            stdout=log, stderr=log, env=dict(os.environ, NOTIFY_SOCKET=notify.path))
    proc.bus_address = address  # for a test that asks the daemon on D-Bus too
    deadline = time.monotonic() + PATIENCE
    while not notify.has("READY", "1"):
        assert proc.poll() is None, open(log.name).read()
        assert time.monotonic() < deadline, "no READY=1:\n" + open(log.name).read()
        time.sleep(0.05)
    yield proc
    proc.terminate()
    assert proc.wait(timeout=20) == 0, open(log.name).read()
    notify.close()
    bus.terminate()
    bus.wait(timeout=10)
