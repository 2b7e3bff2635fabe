# SPDX-License-Identifier: LGPL-2.1-or-later
"""The drift watch end to end: the real accelcald on the emulated MPU6050,
calibrated through the wizard, then the board rests in a few orientations
as it would in use; the emulator moves the sensor's offset (as age or
temperature does) and Sensor.Drift follows, RecalibrationAdvised arrives
once, the journal says it once, and calib-wizard status shows it.  With
refine-offset on, the offset is refitted from the rests and saved as a new
calibration, S untouched."""

import math
import os
import signal
import subprocess
import threading
import time

import pytest

from accelcal_bus import SENSOR, Readings, hold, read_store, run_poses, wait_until
from daemon_fixtures import running_daemon

BOUND_MG = 1.5
# 5 mg along (1, 1, 1): each face below reads about 2.9 mg more than g.
JUMP = 5e-3 * 9.80665 / math.sqrt(3)
FACES = ([1, 0, 0], [0, 1, 0], [0, 0, 1])
REST = 3.5  # s: a rest counts from 2 s of stillness


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    with running_daemon(bus, workdir, extra=["--drift-bound", str(BOUND_MG)]) as d:
        yield d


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
    # Its estimate over time (DriftHistory): a point per value, oldest first.
    early = [(int(t), float(v)) for t, v in client.sensor.DriftHistory()]
    assert early and early[-1][1] == pytest.approx(before), early
    assert all(since_floor - 5 < t / 1e6 < time.time() for t, _ in early), early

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
    print("drift %.2f mg before the jump; advised: %s" % (before, reason))
    drift = client.sensor_property("Drift")
    assert drift > BOUND_MG, drift
    assert client.sensor_property("DriftAdvice") == reason
    # The trail went from below the bound to above it, in time order, and
    # began with the same points.
    trail = [(int(t), float(v)) for t, v in client.sensor.DriftHistory()]
    assert trail[:len(early)] == early, (early, trail)
    assert [t for t, _ in trail] == sorted(t for t, _ in trail)
    assert trail[0][1] < BOUND_MG < trail[-1][1], trail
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
    assert list(client.sensor.DriftHistory()) == [], "afresh with the calibration"


SIX_FACES = ([0, 0, 1], [0, -1, 0], [1, 0, 0], [0, 0, -1], [0, 1, 0], [-1, 0, 0])


def test_refine_offset_saves_a_new_calibration_with_s_untouched(client, emu, truth, daemon,
                                                                 listener):
    # Opt-in: turned on by a reload.
    with open(daemon.config, "w") as f:
        f.write("[accelcald]\nrefine-offset = true\n")
    reloads = daemon.log_text().count("Configuration reloaded")
    daemon.process.send_signal(signal.SIGHUP)
    wait_until(lambda: daemon.log_text().count("Configuration reloaded") > reloads, "the reload")

    run_poses(client, emu, truth)
    client.wizard.Fit()
    client.wizard.Save()
    first = client.sensor_property("CalibrationId")
    matrix = client.sensor_property("Matrix")
    offset = client.sensor_property("Offset")

    jump = [4e-3 * 9.80665, -3e-3 * 9.80665, 3e-3 * 9.80665]  # 5.8 mg
    emu.offset(*jump)
    for _ in range(2):
        for face in SIX_FACES:
            rest(emu, face)
    emu.shake(3.0)
    wait_until(lambda: client.sensor_property("CalibrationId") != first, "a refined calibration")
    emu.still()

    # S untouched, O moved by the jump, saved through the store as a new one.
    assert client.sensor_property("Matrix") == matrix
    moved = [b - a for a, b in zip(offset, client.sensor_property("Offset"))]
    for axis in range(3):
        assert moved[axis] == pytest.approx(jump[axis], abs=1e-3 * 9.80665), (moved, jump)
    _, stored_offset, fields = read_store(daemon.calibration)
    assert fields["method"] == "offset-refinement"
    assert fields["id"] == client.sensor_property("CalibrationId")
    assert stored_offset == pytest.approx(client.sensor_property("Offset"), abs=1e-12)
    assert float(fields["refined_orientations"]) == 6
    assert "Offset refined from calibration %s" % first in daemon.log_text()
    # The watch starts afresh against the new calibration.
    assert client.sensor_property("DriftOrientations") <= 1

    # At an orientation none of the rests saw, the stale offset read 5.6 mg
    # more than g; refined, what is left is the calibration's own error (its
    # 1 s poses: within the 2.5 mg the emulated calibrations are held to).
    direction = [0.48, -0.6, 0.64]
    hold(emu, direction)
    readings = Readings(daemon.socket)
    try:
        readings.accel(20)
        mean = readings.mean(200)
    finally:
        readings.close()
    error_mg = (math.sqrt(sum(v * v for v in mean)) - truth["gravity"]) / 9.80665e-3
    print("refined: %s; held-out |a| - g %.2f mg" % (
        [line for line in daemon.log_text().splitlines() if "Offset refined" in line][-1],
        error_mg))
    assert abs(error_mg) < 2.5, error_mg
