# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald under faults, on the emulated MPU6050 and a private bus:

* the device vanishing and returning RELIABILITY_PLUG_CYCLES (100) times
  while a client streams: every time the daemon reports no-device, recovers
  by itself and the client gets fresh readings, and afterwards it holds no
  more fds and (within a bound) no more memory than before;
* a sensor that saturates or freezes: the wizard rejects the pose with the
  reason and the readings keep flowing;
* a full disk during Save: a refused Save with a named error, the previous
  calibration stored and in effect, the session kept for a retry;
* SIGHUP with a config that is broken only in part: nothing of it applied;
* a board without the sensor: READY=1 on a real NOTIFY_SOCKET once the bus
  name and the socket are up, State no-device;
* driver values checked: a rate other than sampling_frequency is measured,
  reported and used; a scale the driver does not list is State error;
* libiio's own stderr lines reach the journal with a priority;
* idle clients under a low descriptor limit: refused before the daemon's
  reserve is touched, WATCHDOG=1 and reloads go on; the soft limit is
  raised to what max-clients needs.

RELIABILITY_FIGURES names a directory for the measured figures (JSON)."""

import contextlib
import errno
import json
import os
import resource
import socket
import signal
import subprocess
import tempfile
import time

import dbus
import pytest

from reliability import (ERROR, EmuClient, calibrate, fd_targets, process_figures, store_check,
                         sanitized, wait_until)

from accelcal_bus import Accelcald, Client, PrivateBus, Readings, reload_refused  # noqa: E402
from daemon_fixtures import bus, client, daemon, emu  # noqa: E402,F401

CYCLES = int(os.environ.get("RELIABILITY_PLUG_CYCLES", "100"))
WARM_UP = 3
# Allocator arenas and libiio's caches settle during the warm-up; a leak of
# one libiio context (a parsed XML tree, channel arrays: tens of kB) per
# cycle would exceed this ten times over after 100 cycles.
RSS_SLACK_KB = 512


def record(name, figures):
    directory = os.environ.get("RELIABILITY_FIGURES")
    if directory:
        with open(os.path.join(directory, name + ".json"), "w") as f:
            json.dump(figures, f)
    print(name, json.dumps(figures))


@pytest.fixture(scope="module")
def workdir():
    # The store on a disk filesystem (/var/tmp, as the crash test's), where
    # /tmp may be a tmpfs.
    with tempfile.TemporaryDirectory(prefix="accelcal-faults.", dir="/var/tmp") as d:
        os.chmod(d, 0o755)
        yield d


def fresh_reading(readings, after_ns):
    """Reads the socket until a reading taken after `after_ns` (the
    emulator's timestamps are CLOCK_REALTIME) arrives."""
    while True:
        line = readings.accel(1)[0]
        if line["t_ns"] > after_ns:
            return line


@contextlib.contextmanager
def own_daemon(workdir, name, extra=(), env=None, soft_fd_limit=None):
    """An accelcald of the test's own on its own private bus (the module's
    daemon holds the bus name), started with the soft descriptor limit given
    and waited for until READY=1.  The start is timed: daemon.ready_s."""
    directory = os.path.join(workdir, name)
    os.makedirs(directory, exist_ok=True)
    with PrivateBus(directory) as own_bus:
        d = Accelcald(own_bus, directory, extra=extra, wait_ready=False, env=env)
        soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
        if soft_fd_limit:
            resource.setrlimit(resource.RLIMIT_NOFILE, (soft_fd_limit, hard))
        try:
            d.start()  # inherits the limit
        finally:
            resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
        try:
            started = time.monotonic()
            wait_until(lambda: d.notify.has("READY", "1") or not d.alive(),
                       "READY=1 from accelcald", timeout=15)
            d.ready_s = time.monotonic() - started
            assert d.alive(), d.log_text()
            yield d, own_bus
        finally:
            d.stop()


@contextlib.contextmanager
def idle_clients(path, count):
    """`count` clients connected to the readings socket that read only their
    first line; yields those lines as JSON (None: closed before one)."""
    socks = []
    try:
        for _ in range(count):
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.settimeout(10)
            s.connect(path)
            socks.append(s)
        lines = []
        for s in socks:
            data = b""
            while b"\n" not in data:
                chunk = s.recv(4096)
                if not chunk:
                    break
                data += chunk
            lines.append(json.loads(data.split(b"\n", 1)[0]) if b"\n" in data else None)
        yield lines
    finally:
        for s in socks:
            s.close()


def watchdog_pings(notify):
    return sum(1 for m in notify.poll() if m.get("WATCHDOG") == "1")


def test_device_unplugged_and_replugged_leaks_no_fd_and_no_memory(daemon, client, emu):
    readings = Readings(daemon.socket)
    pid = daemon.process.pid

    def cycle():
        emu.unplug()
        wait_until(lambda: client.sensor_property("State") == "no-device", "state no-device")
        plugged = time.time_ns()
        emu.plug()
        wait_until(lambda: client.sensor_property("State") == "streaming", "state streaming")
        # The same client, not a new one: streaming resumed for it.
        fresh_reading(readings, plugged)

    try:
        for _ in range(WARM_UP):
            cycle()
        fds_before, rss_before = process_figures(pid)
        targets_before = fd_targets(pid)
        for _ in range(CYCLES):
            cycle()
        fds_after, rss_after = process_figures(pid)
    finally:
        readings.close()
    figures = {"cycles": CYCLES, "fds_before": fds_before, "fds_after": fds_after,
               "rss_kb_before": rss_before, "rss_kb_after": rss_after}
    record("unplug-plug", figures)
    assert daemon.alive()
    assert fds_after <= fds_before, (figures, targets_before, fd_targets(pid))
    if not sanitized(pid):
        assert rss_after - rss_before <= RSS_SLACK_KB, figures
    # else ASan's quarantine holds freed memory (RSS grows by design), and
    # LeakSanitizer checks at the daemon's exit instead (scripts/sanitize.sh
    # fails on its report).


@pytest.mark.parametrize("mode,reason", [("saturate", "saturated"), ("freeze", "stuck")])
def test_a_saturated_or_frozen_sensor_is_rejected_and_streaming_goes_on(client, emu, daemon,
                                                                        mode, reason):
    truth = EmuClient.truth()
    readings = Readings(daemon.socket)
    try:
        client.start(poses=dbus.UInt32(9), seconds=dbus.Double(1.0),
                     g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
        emu.orient(*[float(v) for v in client.wizard.DescribePose(dbus.UInt32(1))[2]])
        time.sleep(0.2)
        changed = time.time_ns()
        getattr(emu, mode)()
        time.sleep(0.2)
        client.wizard.Capture(dbus.UInt32(1))
        wait_until(lambda: client.signals_named("PoseRejected") or
                   client.signals_named("PoseCaptured"), "pose 1 to be judged")
        assert not client.signals_named("PoseCaptured"), "a %s sensor was accepted" % mode
        pose, why = client.signals_named("PoseRejected")[-1]
        assert pose == 1 and reason in why, why
        # The session asks for the same pose again, and the sensor still
        # streams (the bad readings are delivered as they are).
        assert client.wizard_property("Pose") == 1
        assert client.sensor_property("State") == "streaming"
        during = fresh_reading(readings, changed)
        emu.normal()
        recovered = time.time_ns()
        after = fresh_reading(readings, recovered)
        assert after["seq"] > during["seq"]
        assert client.sensor_property("State") == "streaming"
        client.wizard.Cancel()
    finally:
        readings.close()
    assert daemon.alive()


def test_sighup_with_a_partly_broken_config_applies_none_of_it(daemon, client):
    """Besides tests/bus (rate = fast keeps the rate): a valid new gravity
    next to a broken line must not be applied either, and a streaming
    client is not disturbed."""
    with open(daemon.config) as f:
        good = f.read()
    gravity = client.sensor_property("Gravity")
    readings = Readings(daemon.socket)
    try:
        reload_refused(daemon, "[accelcald]\ngravity = 9.70\nmax-clients = lots\n")
        sent = time.time_ns()
        fresh_reading(readings, sent)
        assert client.sensor_property("Gravity") == gravity
        assert client.sensor_property("ReadingsSocket") == daemon.socket
        # The valid file is taken on the next SIGHUP: the refusal was about
        # the file, not a stuck reload.
        with open(daemon.config, "w") as f:
            f.write("[accelcald]\ngravity = 9.70\n")
        daemon.process.send_signal(signal.SIGHUP)
        wait_until(lambda: abs(client.sensor_property("Gravity") - 9.70) < 1e-12,
                   "the good config to be applied")
    finally:
        readings.close()
        with open(daemon.config, "w") as f:
            f.write(good)
        daemon.process.send_signal(signal.SIGHUP)
    assert daemon.alive()


def test_save_on_a_full_disk_keeps_the_old_calibration(client, emu, daemon):
    truth = EmuClient.truth()
    store = os.path.dirname(daemon.calibration)
    if not os.path.exists(daemon.calibration):
        calibrate(client, emu, truth["gravity"])
        client.wizard.Save()
    with open(daemon.calibration, "rb") as f:
        before = f.read()
    matrix = client.sensor_property("Matrix")
    # A 64 KiB tmpfs over the store directory, holding the old file, then
    # filled to the last byte.
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k,mode=0755", "accelcal-full", store],
                   check=True)
    try:
        with open(daemon.calibration, "wb") as f:
            f.write(before)
        fill = os.open(os.path.join(store, "filler"), os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            for chunk in (4096, 1):
                try:
                    while True:
                        os.write(fill, b"\0" * chunk)
                except OSError as e:
                    assert e.errno == errno.ENOSPC, e
        finally:
            os.close(fill)
        calibrate(client, emu, truth["gravity"])
        with pytest.raises(dbus.DBusException) as e:
            client.wizard.Save()
        assert e.value.get_dbus_name() == ERROR + "StoreFailed", e.value.get_dbus_message()
        assert daemon.calibration in e.value.get_dbus_message()
        with open(daemon.calibration, "rb") as f:
            assert f.read() == before
        store_check(daemon.calibration)
        assert client.sensor_property("Matrix") == matrix
        assert client.wizard_property("State") == "review"
        assert sorted(os.listdir(store)) == sorted(["filler", os.path.basename(daemon.calibration)])
        # Room again: the kept session saves.
        os.unlink(os.path.join(store, "filler"))
        client.wizard.Save()
        now = store_check(daemon.calibration)
        assert client.sensor_property("Matrix") == now["S"]
    finally:
        subprocess.run(["umount", store], check=True)
    assert daemon.alive()


@pytest.mark.parametrize("jump_s", [3600, -3600])
def test_a_clock_jump_neither_fakes_a_capture_nor_stops_streaming(client, emu, daemon, jump_s):
    """The driver stamps samples with CLOCK_REALTIME; a step of that clock
    in the middle of a pose must not pass for an hour of stillness (a pose
    of a few samples accepted) nor leave the capture waiting forever, and
    the readings go on."""
    truth = EmuClient.truth()
    rate = client.sensor_property("SampleRate")
    seconds = 1.0
    readings = Readings(daemon.socket)
    try:
        client.start(poses=dbus.UInt32(9), seconds=dbus.Double(seconds),
                     g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
        emu.still()
        emu.orient(*[float(v) for v in client.wizard.DescribePose(dbus.UInt32(1))[2]])
        time.sleep(0.3)
        client.wizard.Capture(dbus.UInt32(1))
        time.sleep(0.2)
        mark = emu.clockjump(int(jump_s * 1e9))
        # Within the wizard's capture timeout (20 s) plus slack: a capture
        # ends, one way or the other.
        wait_until(lambda: client.signals_named("PoseRejected") or
                   client.signals_named("PoseCaptured"), "pose 1 to be judged", timeout=40)
        if client.signals_named("PoseCaptured"):
            path = os.path.join(daemon.directory, "clockjump%d.json" % jump_s)
            if os.path.exists(path):
                os.unlink(path)
            with open(path, "x") as f:
                client.wizard.ExportCapture(dbus.types.UnixFd(f))
            with open(path) as f:
                samples = json.load(f)["poses"][0]["samples"]
            # A still second really held: not cut short by the jump.
            assert len(samples) >= 0.9 * seconds * rate, len(samples)
        # The readings go on past the jump, with the jumped timestamps.
        line = readings.accel(1)[0]
        while line["seq"] < mark["seq"]:
            line = readings.accel(1)[0]
        assert client.sensor_property("State") == "streaming"
        client.wizard.Cancel()
    finally:
        readings.close()
    assert daemon.alive()


def test_a_board_without_the_sensor_is_ready_and_says_no_device(workdir):
    """No device (a name the board does not have, so the emulated one does
    not count): accelcald must still send READY=1, once its bus name and
    socket are up, or D-Bus/socket activation would hit the start timeout and
    Restart= would loop.  The state is no-device, on D-Bus and the socket, and
    the daemon keeps looking (the name comes back when the device does)."""
    with own_daemon(workdir, "no-device", extra=["--device", "bmi160"]) as (d, own_bus):
        ready = [m for m in d.notify.poll() if m.get("READY") == "1"][0]
        assert "sensor" in ready.get("STATUS", ""), ready
        c = Client(own_bus.address)
        try:
            assert c.sensor_property("State") == "no-device"
            assert c.sensor_property("ReadingsSocket") == d.socket
        finally:
            c.close()
        readings = Readings(d.socket)
        try:
            assert readings.hello["class"] == "HELLO"
        finally:
            readings.close()
        # Still alive and still ready a while later: no restart loop.
        time.sleep(1.5)
        assert d.alive()
        assert sum(1 for m in d.notify.poll() if m.get("READY") == "1") == 1
    record("no_device_ready", {"ready_s": round(d.ready_s, 3)})


def test_a_rate_off_sampling_frequency_is_measured_reported_and_used(daemon, client, emu):
    """sampling_frequency says 50 Hz, the chip delivers 20/s: the log says
    so, SampleRate and the socket's HELLO carry the measured rate, and once
    the chip delivers what the driver says again, that rate is back."""
    wait_until(lambda: client.sensor_property("State") == "streaming", "streaming")
    assert client.sensor_property("SampleRate") == 50
    warned = daemon.log_text().count("the timestamps say")
    emu.deliver(20)
    try:
        started = time.monotonic()
        wait_until(lambda: abs(client.sensor_property("SampleRate") - 20) < 0.5,
                   "SampleRate to show the measured 20/s", timeout=15)
        detected_s = time.monotonic() - started
        assert daemon.log_text().count("the timestamps say") > warned
        readings = Readings(daemon.socket)
        try:
            assert abs(readings.hello["rate_hz"] - 20) < 0.5, readings.hello
        finally:
            readings.close()
    finally:
        emu.deliver(None)
    wait_until(lambda: client.sensor_property("SampleRate") == 50, "SampleRate back to 50")
    record("measured_rate", {"detected_s": round(detected_s, 2)})


def test_a_scale_the_driver_does_not_list_is_an_error_with_a_message(workdir, emu):
    """in_accel_scale = 1e308 (accepted before): every reading would be
    garbage.  The sensor is in State error, the log and STATUS= say why,
    and the daemon is ready (it serves its state)."""
    emu.attr("in_accel_scale", "1e308")
    try:
        with own_daemon(workdir, "bad-scale") as (d, own_bus):
            c = Client(own_bus.address)
            try:
                assert c.sensor_property("State") == "error"
            finally:
                c.close()
            message = "in_accel_scale '1e308' is not one of the driver's scales"
            assert message in d.log_text()
            assert any(message in m.get("STATUS", "") for m in d.notify.poll())
    finally:
        emu.restore()


def test_every_line_on_stderr_has_a_priority_libiios_too(daemon, client):
    """journald files a line by its "<N>" prefix; libiio writes its own
    ("WARNING: High-speed mode not enabled" on the emulated device, whose
    FIFO has no mmap) without one.  Every line accelcald wrote has one, and
    libiio's keep their word's priority."""
    wait_until(lambda: client.sensor_property("State") == "streaming", "streaming")
    lines = [line for line in daemon.log_text().splitlines() if line]
    assert lines
    unprefixed = [line for line in lines
                  if not (len(line) > 3 and line[0] == "<" and line[1] in "01234567"
                          and line[2] == ">")]
    assert not unprefixed, unprefixed[:5]
    assert "<4>WARNING: High-speed mode not enabled" in lines


def test_idle_clients_never_take_the_descriptors_the_daemon_needs(workdir):
    """max-clients 1000 under a limit of 256 descriptors (prlimit on the
    running daemon): 400 idle clients connect.  The daemon refuses the ones
    that would eat into its reserve with a reason, and keeps what systemd
    and the admin need: WATCHDOG=1 goes on (sd_notify needs a socket), a
    SIGHUP reload completes (RELOADING=1, then the log says so), D-Bus
    answers."""
    with own_daemon(workdir, "fd-reserve", extra=["--device", "bmi160", "--max-clients", "1000"],
                    env={"WATCHDOG_USEC": "200000"}) as (d, own_bus):
        resource.prlimit(d.process.pid, resource.RLIMIT_NOFILE, (256, 256))
        with idle_clients(d.socket, 400) as lines:
            accepted = sum(1 for j in lines if j and j["class"] == "HELLO")
            refused = sum(1 for j in lines if j and j.get("code") == "too-many-clients")
            assert accepted + refused == len(lines), lines[-3:]
            assert 100 < accepted < 256 - 32, accepted
            pings = watchdog_pings(d.notify)
            time.sleep(1.0)
            pings_per_s = watchdog_pings(d.notify) - pings
            assert pings_per_s >= 3, "WATCHDOG=1 stopped"
            reloads = sum(1 for m in d.notify.poll() if m.get("RELOADING") == "1")
            d.process.send_signal(signal.SIGHUP)
            wait_until(lambda: sum(1 for m in d.notify.poll() if m.get("RELOADING") == "1")
                       > reloads and d.log_text().count("Configuration reloaded") >= 1,
                       "the reload to complete", timeout=10)
            c = Client(own_bus.address)
            try:
                assert c.sensor_property("State") == "no-device"
            finally:
                c.close()
            assert "the descriptor limit 256 is reached" in d.log_text()
        assert d.alive()
    record("fd_reserve", {"limit": 256, "clients_tried": 400, "accepted": accepted,
                          "refused": refused, "watchdog_pings_per_s": pings_per_s})


def test_the_soft_descriptor_limit_is_raised_for_max_clients(workdir):
    """Started with the default soft limit of 1024 (and a higher hard one),
    max-clients 1500: the daemon raises its soft limit to what 1500 clients
    need and serves 1200 of them."""
    hard = resource.getrlimit(resource.RLIMIT_NOFILE)[1]
    if hard != resource.RLIM_INFINITY and hard < 4096:
        pytest.fail("the hard descriptor limit %d is below 4096" % hard)
    with own_daemon(workdir, "fd-raise", extra=["--device", "bmi160", "--max-clients", "1500"],
                    soft_fd_limit=1024) as (d, _own_bus):
        raised = resource.prlimit(d.process.pid, resource.RLIMIT_NOFILE)[0]
        assert raised >= 1500 + 32, raised
        with idle_clients(d.socket, 1200) as lines:
            accepted = sum(1 for j in lines if j and j["class"] == "HELLO")
            assert accepted == 1200, [j for j in lines if not j or j["class"] != "HELLO"][:3]
        assert d.alive()
    record("fd_raise", {"soft_before": 1024, "soft_after": raised, "clients": 1200})