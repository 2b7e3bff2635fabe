# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald with something other than a regular file where the calibration
store or accelcald.conf should be (issue 15), on the emulated MPU6050 and a
private bus.

Whoever can replace one of those files must not be able to stop the daemon.
A FIFO used to hang it in open(): at start no READY=1 and SIGTERM ignored,
on SIGHUP a stopped event loop and so no watchdog.  Now:

* the store a FIFO, a symbolic link, a directory or an oversized file, at
  start or on SIGHUP: READY=1, the store refused with a message saying what
  is there, readings uncalibrated, the thing left as it is, SIGTERM obeyed;
* accelcald.conf a FIFO on SIGHUP: READY=1 again, the running settings kept;
* accelcald.conf a FIFO at start: a prompt exit with the reason (a broken
  config never starts the daemon, docs/configuration.md), never a hang;
* and descriptors: under the unit's LimitNOFILE= (conf/accelcald.service.in)
  the largest max-clients (4096) connects, and the daemon still reloads
  (the config and the store need descriptors) and answers on the bus.

Each wait is bounded by BOUND: a daemon that hangs fails the test, and one
that did not obey SIGTERM is killed afterwards so nothing is left running."""

import contextlib
import os
import re
import resource
import signal
import socket
import stat
import time

import pytest

from reliability import process_figures, wait_until

from accelcal_bus import Accelcald, Client, Readings  # noqa: E402
from daemon_fixtures import bus, workdir  # noqa: E402,F401

# Far longer than a start or a reload takes (under a second here); short
# enough that a hang is reported as such.
BOUND = 15.0
# The daemon's limit for the store and the config (daemon/store).
MAX_FILE = 64 * 1024
UNIT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "conf",
                    "accelcald.service.in")
MAX_CLIENTS = 4096  # the largest max-clients accelcald accepts


@contextlib.contextmanager
def running(daemon):
    """The daemon, stopped with SIGTERM at the end, and SIGKILLed if it
    ignores it (the test then fails on stop_cleanly)."""
    try:
        yield daemon
    finally:
        if daemon.process and daemon.process.poll() is None:
            daemon.process.kill()
            daemon.process.wait(timeout=10)
        print(daemon.log_text()[-6000:])


def new_daemon(bus, workdir, name, **kwargs):
    directory = os.path.join(workdir, name)
    os.makedirs(os.path.join(directory, "store"), exist_ok=True)
    return Accelcald(bus, directory, wait_ready=False, **kwargs)


def wait_ready(daemon, after=0):
    """READY=1 among the notify messages from index `after` on."""
    wait_until(lambda: any(m.get("READY") == "1" for m in daemon.notify.poll()[after:]) or
               daemon.process.poll() is not None, "READY=1", timeout=BOUND)
    assert daemon.process.poll() is None, "accelcald exited: " + daemon.log_text()[-4000:]


def stop_cleanly(daemon):
    daemon.process.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + BOUND
    while daemon.process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert daemon.process.poll() == 0, "SIGTERM not obeyed within %.0f s" % BOUND


def reload(daemon):
    """SIGHUP, and READY=1 after the RELOADING=1 it causes."""
    before = len(daemon.notify.poll())
    daemon.process.send_signal(signal.SIGHUP)
    wait_until(lambda: any(m.get("RELOADING") == "1" for m in daemon.notify.poll()[before:]),
               "RELOADING=1", timeout=BOUND)
    messages = daemon.notify.poll()
    reloading = next(i for i in range(before, len(messages)) if messages[i].get("RELOADING"))
    wait_ready(daemon, after=reloading + 1)


def assert_serving(daemon, bus):
    """The event loop runs: the bus answers and fresh readings arrive."""
    client = Client(bus.address)
    try:
        assert client.sensor_property("State") == "streaming"
        readings = Readings(daemon.socket)
        try:
            assert len(readings.accel(5)) == 5
        finally:
            readings.close()
        return client.sensor_property("Calibrated"), client.sensor_property("CalibrationError")
    finally:
        client.close()


def make_fifo(path):
    os.mkfifo(path, 0o644)


def make_symlink(path):
    target = path + ".target"
    with open(target, "w") as f:
        f.write("[calibration]\nformat = accelcal-calibration/1\n")
    os.symlink(target, path)


def make_directory(path):
    os.mkdir(path)


def make_oversized(path):
    # Sparse: refused from fstat's size, before a byte is read.
    with open(path, "w") as f:
        f.truncate(16 * MAX_FILE)


NOT_A_STORE = {
    "fifo": (make_fifo, "a FIFO, not a regular file"),
    "symlink": (make_symlink, "a symbolic link (not followed)"),
    "directory": (make_directory, "a directory, not a regular file"),
    "oversized": (make_oversized, "larger than %d" % MAX_FILE),
}


@pytest.mark.parametrize("kind", sorted(NOT_A_STORE))
def test_a_store_that_is_not_a_regular_file_is_refused_at_start(bus, workdir, kind):
    make, message = NOT_A_STORE[kind]
    daemon = new_daemon(bus, workdir, "store-start-" + kind)
    make(daemon.calibration)
    with running(daemon):
        daemon.start()
        wait_ready(daemon)
        calibrated, error = assert_serving(daemon, bus)
        assert not calibrated
        assert message in error, error
        assert message in daemon.log_text()
        before = os.lstat(daemon.calibration)
        stop_cleanly(daemon)
        after = os.lstat(daemon.calibration)
        assert stat.S_IFMT(after.st_mode) == stat.S_IFMT(before.st_mode), "the store was replaced"


def test_a_store_replaced_by_a_fifo_is_refused_on_sighup(bus, workdir):
    daemon = new_daemon(bus, workdir, "store-sighup")
    with running(daemon):
        daemon.start()
        wait_ready(daemon)
        make_fifo(daemon.calibration)
        reload(daemon)
        calibrated, error = assert_serving(daemon, bus)
        assert not calibrated
        assert "a FIFO, not a regular file" in error, error
        # Watchdog pings go on (the unit's WatchdogSec= is not set here, so
        # the loop's liveness is what the bus and the readings show above).
        stop_cleanly(daemon)
    assert stat.S_ISFIFO(os.lstat(daemon.calibration).st_mode)


def test_a_config_replaced_by_a_fifo_on_sighup_keeps_the_running_settings(bus, workdir):
    daemon = new_daemon(bus, workdir, "config-sighup", config_text="[accelcald]\ngravity = 9.8\n")
    with running(daemon):
        daemon.start()
        wait_ready(daemon)
        os.unlink(daemon.config)
        make_fifo(daemon.config)
        reload(daemon)
        log = daemon.log_text()
        assert "keeping the running one" in log
        assert "%s: a FIFO, not a regular file" % daemon.config in log, log[-3000:]
        assert_serving(daemon, bus)
        client = Client(bus.address)
        try:
            assert client.sensor_property("Gravity") == pytest.approx(9.8)
        finally:
            client.close()
        stop_cleanly(daemon)


def test_a_config_that_is_a_fifo_at_start_stops_the_start_at_once(bus, workdir):
    daemon = new_daemon(bus, workdir, "config-start")
    make_fifo(daemon.config)
    with running(daemon):
        daemon.start()
        deadline = time.monotonic() + BOUND
        while daemon.process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert daemon.process.poll() not in (None, 0), "accelcald hung or started on it"
        assert not daemon.notify.has("READY", "1")
        assert "%s: a FIFO, not a regular file" % daemon.config in daemon.log_text()


def unit_nofile():
    found = re.findall(r"^LimitNOFILE=(\d+)$", open(UNIT).read(), re.M)
    assert len(found) == 1, found
    return int(found[0])


def test_the_unit_s_descriptor_limit_holds_the_largest_max_clients(bus, workdir):
    limit = unit_nofile()
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    assert hard >= limit + MAX_CLIENTS + 64, "this test needs a hard limit of %d" % (
        limit + MAX_CLIENTS + 64)
    daemon = new_daemon(bus, workdir, "nofile", extra=["--max-clients", str(MAX_CLIENTS)])
    # accelcald with the limits accelcald.service gives it, soft and hard.
    wrapper = os.path.join(daemon.directory, "accelcald-limited")
    with open(wrapper, "w") as f:
        f.write('#!/bin/sh\nexec prlimit --nofile=%d:%d "%s" "$@"\n' %
                (limit, limit, os.environ["ACCELCALD"]))
    os.chmod(wrapper, 0o755)
    real = os.environ["ACCELCALD"]
    clients = []
    try:
        resource.setrlimit(resource.RLIMIT_NOFILE, (limit + MAX_CLIENTS + 64, hard))
        with running(daemon):
            os.environ["ACCELCALD"] = wrapper
            try:
                daemon.start()
            finally:
                os.environ["ACCELCALD"] = real
            wait_ready(daemon)
            pid = daemon.process.pid
            assert open("/proc/%d/limits" % pid).read().split("Max open files")[1].split()[:2] \
                == [str(limit)] * 2
            idle_fds = process_figures(pid)[0]
            for _ in range(MAX_CLIENTS):
                c = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                c.settimeout(BOUND)
                c.connect(daemon.socket)
                clients.append(c)
            for c in clients:
                hello = c.recv(4096)
                assert b'"HELLO"' in hello, hello[:200]
            busy_fds = process_figures(pid)[0]
            # One more is refused with a reason, not left hanging.
            extra = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            extra.settimeout(BOUND)
            extra.connect(daemon.socket)
            assert b"too-many-clients" in extra.recv(4096)
            extra.close()
            # Full: a reload still opens the config and the store, the bus
            # still answers.
            reload(daemon)
            assert "Configuration reloaded" in daemon.log_text()
            client = Client(bus.address)
            try:
                assert client.sensor_property("State") == "streaming"
            finally:
                client.close()
            print("descriptors: %d idle, %d with %d clients, limit %d" %
                  (idle_fds, busy_fds, MAX_CLIENTS, limit))
            # One descriptor a client: closing them all gives back at least
            # MAX_CLIENTS.  Counted against the count with them gone, not
            # the one taken just after READY=1, which can still hold a file
            # the start-up is reading (seen under ASan: 4109 - 14 = 4095).
            for c in clients:
                c.close()
            clients = []
            deadline = time.monotonic() + BOUND
            while process_figures(pid)[0] > busy_fds - MAX_CLIENTS and \
                    time.monotonic() < deadline:
                time.sleep(0.1)
            assert busy_fds - process_figures(pid)[0] >= MAX_CLIENTS
            assert_serving(daemon, bus)
            stop_cleanly(daemon)
    finally:
        for c in clients:
            c.close()
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
