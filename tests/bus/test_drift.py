# SPDX-License-Identifier: LGPL-2.1-or-later
"""The drift watch end to end: the real accelcald on the emulated MPU6050,
calibrated through the wizard, then the board rests in a few orientations
as it would in use; the emulator moves the sensor's offset (as age or
temperature does) and Sensor.Drift follows, RecalibrationAdvised arrives
once, the journal says it once, and calib-wizard status shows it."""

import math
import os
import subprocess
import threading
import time

import pytest

from accelcal_bus import SENSOR, Accelcald, Client, Readings, hold, run_poses, wait_until

BOUND_MG = 1.5
# 5 mg along (1, 1, 1): each face below reads about 2.9 mg more than g.
JUMP = 5e-3 * 9.80665 / math.sqrt(3)
FACES = ([1, 0, 0], [0, 1, 0], [0, 0, 1])
REST = 3.5  # s: a rest counts from 2 s of stillness


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    d = Accelcald(bus, os.path.join(workdir, "daemon"), extra=["--drift-bound", str(BOUND_MG)])
    os.makedirs(d.directory, exist_ok=True)
    with d:
        yield d
    print(d.log_text()[-20000:])


@pytest.fixture
def listener(daemon):
    """A readings-socket client that keeps reading: someone the samples flow
    for (the drift watch itself never keeps the sensor streaming)."""
    readings = Readings(daemon.socket)
    stop = threading.Event()

    def drain():
        while not stop.is_set():
            try:
                readings.file.readline()
            except OSError:
                return

    thread = threading.Thread(target=drain, daemon=True)
    thread.start()
    yield readings
    stop.set()
    readings.close()


def rest(emu, direction, seconds=REST):
    """The board is put down in `direction` and left there."""
    hold(emu, direction)
    end = time.monotonic() + seconds
    wait_until(lambda: time.monotonic() > end, "the rest to last", timeout=seconds + 5)


def advices(client):
    return client.signals_named("RecalibrationAdvised")


def test_an_offset_jump_after_calibration_is_advised_once(client, emu, truth, daemon, listener):
    client.connection.add_signal_receiver(client._on_signal, dbus_interface=SENSOR,
                                          signal_name="RecalibrationAdvised",
                                          member_keyword="member")
    assert client.sensor_property("DriftBound") == pytest.approx(BOUND_MG)
    assert math.isnan(client.sensor_property("Drift"))  # uncalibrated: nothing to watch

    run_poses(client, emu, truth)
    client.wizard.Fit()
    client.wizard.Save()
    assert client.sensor_property("Calibrated") is True
    assert math.isnan(client.sensor_property("Drift"))  # afresh with the calibration
    assert client.sensor_property("DriftOrientations") == 0

    # Use before the jump: the watch sees the calibration good.
    since_floor = time.time()
    for face in FACES:
        rest(emu, face)
    emu.shake(3.0)  # picked up: the last rest ends
    wait_until(lambda: client.sensor_property("DriftOrientations") == 3, "three orientations")
    before = client.sensor_property("Drift")
    assert before < 1.0, before
    assert client.sensor_property("DriftStillPeriods") == 3
    since = client.sensor_property("DriftSince") / 1e6
    assert since_floor - 5 < since < time.time()
    assert advices(client) == []
    assert client.sensor_property("DriftAdvice") == ""

    # The offset moves; each orientation shows it from its second rest on.
    emu.offset(JUMP, JUMP, JUMP)
    for _ in range(3):
        for face in FACES:
            rest(emu, face)
            if advices(client):
                break
        if advices(client):
            break
    emu.shake(3.0)
    wait_until(lambda: advices(client), "RecalibrationAdvised")
    reason = advices(client)[0][0]
    assert "3 orientations" in reason and "bound of 1.50 mg" in reason, reason
    drift = client.sensor_property("Drift")
    assert drift > BOUND_MG, drift
    assert client.sensor_property("DriftAdvice") == reason
    # Once: more rests above the bound say nothing new.
    for face in FACES[:2]:
        rest(emu, face)
    emu.shake(3.0)
    time.sleep(1)
    wait_until(lambda: True, "pending signals")
    assert len(advices(client)) == 1
    assert daemon.log_text().count("Recalibration advised") == 1

    # calib-wizard status shows the figure and the advice.
    status = subprocess.run([os.environ["CALIB_WIZARD"], "--bus", daemon.bus.address, "status"],
                            capture_output=True, text=True, timeout=60)
    assert status.returncode == 0, status.stderr
    assert "Drift:" in status.stdout and "recalibration advised" in status.stdout, status.stdout

    # A new calibration starts the watch afresh.
    emu.offset(0, 0, 0)
    emu.still()
    client.sensor.Reset()
    wait_until(lambda: math.isnan(client.sensor_property("Drift")), "Drift reset")
    assert client.sensor_property("DriftAdvice") == ""
