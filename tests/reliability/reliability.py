# SPDX-License-Identifier: LGPL-2.1-or-later
"""Helpers of the reliability tests.  The private bus, accelcald and the
D-Bus client come from the bus tests (tests/bus/accelcal_bus.py), imported,
not copied; what is here is only what those lack: the daemon's own store
validator as a command, fast calibration sessions to Save, the resource
figures of a process, and the project's users in a private user database."""

import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.environ.get("ACCELCAL_BUS_TESTS_DIR",
                                  os.path.join(os.path.dirname(__file__), "..", "bus")))

import dbus  # noqa: E402

from accelcal_bus import (ERROR, PATIENCE, Accelcald, Client, EmuClient,  # noqa: E402,F401
                          PrivateBus, capture_and_wait, restart_calibrated, wait_until)

# Samples of the previous orientation still in the pipeline (one libiio
# refill of rate/25 samples plus the emulator's watermark) must not reach a
# capture: at 200 Hz that is well under this.
SETTLE = 0.15

SYSUSERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "conf",
                        "sysusers.conf")


@contextlib.contextmanager
def private_user_database():
    """The users and groups of conf/sysusers.conf added to a private copy of
    the user database, bound over /etc/passwd and /etc/group in this (the
    emulator's private) mount namespace: the host's, which the packaging
    suite installs into at the same time, is never touched."""
    root = tempfile.mkdtemp(prefix="accelcal-users.")
    os.makedirs(os.path.join(root, "etc"))
    for name in ("passwd", "group", "shadow", "gshadow"):
        if os.path.exists("/etc/" + name):
            shutil.copy("/etc/" + name, os.path.join(root, "etc", name))
    mounted = []
    try:
        out = subprocess.run(["systemd-sysusers", "--root=" + root, SYSUSERS],
                             capture_output=True, text=True, timeout=PATIENCE)
        assert out.returncode == 0, "systemd-sysusers: " + out.stdout + out.stderr
        for name in ("passwd", "group"):
            subprocess.run(["mount", "--bind", os.path.join(root, "etc", name), "/etc/" + name],
                           check=True)
            mounted.append("/etc/" + name)
        yield
    finally:
        for path in mounted:
            subprocess.run(["umount", path])
        shutil.rmtree(root, ignore_errors=True)


def store_check(path, scale=None):
    """The file as accelcald's parser and validator see it: a dict (id, S
    row-major, O, scale, ...) or raises AssertionError with the reason."""
    args = [os.environ["ACCELCAL_STORE_CHECK"], path] + ([repr(scale)] if scale else [])
    out = subprocess.run(args, capture_output=True, text=True, timeout=PATIENCE)
    assert out.returncode == 0, "store refused: %s" % out.stderr.strip()
    return json.loads(out.stdout)


def store_valid(path, scale=None):
    out = subprocess.run([os.environ["ACCELCAL_STORE_CHECK"], path] +
                         ([repr(scale)] if scale else []),
                         capture_output=True, text=True, timeout=PATIENCE)
    return out.returncode == 0


def calibrate(client, emu, gravity, seconds=1.0, poses=9):
    """Runs a wizard session to review with manual captures (the test holds
    the board in each pose asked for); returns Fit()'s S and O.  A pose the
    wizard rejects (samples of the previous pose still arriving) is held
    again, a bounded number of times."""
    client.start(poses=dbus.UInt32(poses), seconds=dbus.Double(seconds),
                 g=dbus.Double(gravity), auto=dbus.Boolean(False))
    for pose in range(1, poses + 1):
        direction = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(pose))[2]]
        for attempt in range(5):
            emu.still()
            emu.orient(*direction)
            time.sleep(SETTLE * (attempt + 1))
            outcome, _ = capture_and_wait(client, pose)
            if outcome == "captured":
                break
        else:
            raise AssertionError("pose %d rejected 5 times: %s" %
                                 (pose, client.signals_named("PoseRejected")[-1]))
    assert client.wizard_property("State") == "review"
    report = json.loads(str(client.wizard.Fit()["report"]))
    return [float(v) for row in report["S"] for v in row], [float(v) for v in report["O"]]


def process_figures(pid):
    """Open fds and resident memory (kB) of a process, from /proc."""
    fds = len(os.listdir("/proc/%d/fd" % pid))
    rss = None
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    return fds, rss


def fd_targets(pid):
    """What the fds point at (for a readable message when they grow)."""
    out = []
    for fd in sorted(os.listdir("/proc/%d/fd" % pid), key=int):
        try:
            out.append(os.readlink("/proc/%d/fd/%s" % (pid, fd)))
        except OSError:
            pass
    return out


def sanitized(pid):
    """True for an accelcald built with AddressSanitizer: its RSS grows by
    design (shadow memory, the quarantine), so memory bounds apply only to an
    unsanitized daemon and LeakSanitizer stands in for them."""
    with open("/proc/%d/maps" % pid) as f:
        return "libasan" in f.read()
