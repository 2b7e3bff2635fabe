# SPDX-License-Identifier: LGPL-2.1-or-later
"""Idle (issue 17): with no readings client, no calibration and no
GetReading for idle-timeout, accelcald turns the sensor off (the IIO buffer
disabled) and wakes no more; State says "idle"; the first client or call
starts it again.  The real accelcald on a private bus and the emulated
MPU6050, with --idle-timeout 1."""
import os
import time

import pytest

from accelcal_bus import Client, EmuClient, PrivateBus, Readings, wait_until
from daemon_fixtures import running_daemon

IDLE_S = 1


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    directory = str(tmp_path_factory.mktemp("idle"))
    os.chmod(directory, 0o755)
    with PrivateBus(directory) as bus, \
            running_daemon(bus, directory, extra=["--idle-timeout", str(IDLE_S)]) as daemon:
        client = Client(bus.address)
        yield daemon, client
        client.close()


def status_of(pid):
    fields = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            fields[key] = value.strip()
    return fields


def wakeups(pid):
    """Context switches of every thread of `pid`: each is a wake-up (a
    thread that sleeps in epoll_wait and is woken switches once)."""
    total = 0
    for tid in os.listdir(f"/proc/{pid}/task"):
        s = status_of(f"{pid}/task/{tid}")
        total += int(s["voluntary_ctxt_switches"]) + int(s["nonvoluntary_ctxt_switches"])
    return total


def wait_idle(client, emu):
    wait_until(lambda: client.sensor_property("State") == "idle", "State idle",
               timeout=IDLE_S + 10)
    assert emu.status()["buffer_enabled"] is False


def test_idle_after_the_idle_time_with_the_buffer_off_and_no_wake_up(setup):
    daemon, client = setup
    with EmuClient() as emu:
        wait_idle(client, emu)
        assert "Idle" in daemon.log_text()
        # The reply to our State query reaches us before the daemon has gone
        # back to epoll_wait, and going to sleep is a context switch: let it
        # (seen under ASan in CI: 253 - 252) before counting.
        time.sleep(0.5)
        before = wakeups(daemon.process.pid)
        time.sleep(3)
        # No timer, no sensor, nothing: not one wake-up (no WATCHDOG_USEC here).
        assert wakeups(daemon.process.pid) - before == 0


def test_a_readings_client_wakes_it_and_its_leaving_lets_it_idle_again(setup):
    daemon, client = setup
    with EmuClient() as emu:
        wait_idle(client, emu)
        started = time.monotonic()
        readings = Readings(daemon.socket)
        first = readings.accel(1)[0]
        print(f"first reading {time.monotonic() - started:.3f} s after connecting to an idle daemon")
        assert client.sensor_property("State") == "streaming"
        assert emu.status()["buffer_enabled"] is True
        # Kept on while the client is there, well past the idle time.
        time.sleep(IDLE_S + 1)
        assert client.sensor_property("State") == "streaming"
        later = readings.accel(5)
        assert later[0]["seq"] > first["seq"]
        readings.close()
        wait_idle(client, emu)


def test_get_reading_wakes_it_and_answers_with_a_fresh_sample(setup):
    daemon, client = setup
    with EmuClient() as emu:
        wait_idle(client, emu)
        started = time.time_ns()
        corrected, raw, t_ns = client.sensor.GetReading(timeout=30)
        assert 9.0 < sum(float(v) ** 2 for v in corrected) ** 0.5 < 10.6
        assert int(t_ns) >= started - 1e9  # taken after the wake-up, not before the idle
        assert client.sensor_property("State") == "streaming"
        # The call was a use: idle again after the idle time.
        wait_idle(client, emu)


def test_a_calibration_keeps_it_on_and_starting_one_wakes_it(setup):
    daemon, client = setup
    with EmuClient() as emu:
        wait_idle(client, emu)
        client.start(poses=9)
        try:
            wait_until(lambda: client.sensor_property("State") == "streaming", "State streaming")
            time.sleep(IDLE_S + 1)
            assert client.sensor_property("State") == "streaming"
            assert client.wizard_property("State") in ("waiting", "capturing")
        finally:
            client.wizard.Cancel()
        wait_idle(client, emu)
