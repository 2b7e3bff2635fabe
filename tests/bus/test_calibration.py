# SPDX-License-Identifier: LGPL-2.1-or-later
"""A calibration end to end over D-Bus on the emulated MPU6050: the test
holds the board in each pose the wizard asks for (emuctl orient), and the
result is judged against the simulator's true S and O, and at held-out
orientations the fit never saw.  Then the ways a run can go wrong."""

import contextlib
import json
import math
import os
import random
import signal
import stat
import subprocess
import time

import dbus
import pytest

from accelcal_bus import (ERROR, SETTLE, Accelcald, Client, Readings, capture, dbus_error_name,
                          hold, read_store, restart_calibrated, run_poses, wait_until)

# Held-out accuracy the daemon must reach (issue 4): 2.5 mg.
TOLERANCE = 2.5e-3 * 9.80665


def ensure_saved(client, emu, truth, daemon):
    """Saves a calibration from a full run unless the store already holds one."""
    if not os.path.exists(daemon.calibration):
        run_poses(client, emu, truth)
        client.wizard.Fit()
        client.wizard.Save()


def held_out_directions(count, seed=4):
    """Orientations away from every pose of the designs."""
    rng = random.Random(seed)
    out = []
    while len(out) < count:
        v = [rng.gauss(0, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        v = [x / n for x in v]
        # Away from the faces and the 45-degree tilts.
        if max(abs(x) for x in v) < 0.9 and min(abs(x) for x in v) > 0.15:
            out.append(v)
    return out


def test_nine_pose_calibration_recovers_the_true_sensor(client, emu, truth, daemon):
    g = truth["gravity"]
    run_poses(client, emu, truth)
    result = client.wizard.Fit()
    # The figures come once: in the report, nowhere else.
    assert set(result.keys()) == {"report"}
    report = json.loads(str(result["report"]))
    assert report["status"] == "ok"
    S = [float(v) for row in report["S"] for v in row]
    O = [float(v) for v in report["O"]]
    assert len(S) == 9 and len(O) == 3
    for key in ("residual_rms", "conditioning", "iterations", "six_position_rms", "poses"):
        assert key in report, key
    assert "loo_rms" not in report  # nine poses: nothing held out

    client.wizard.Save()
    assert client.wizard_property("State") == "idle"
    assert client.wizard_property("Owner") == ""

    # The store holds the true sensor.
    stored_S, stored_O, fields = read_store(daemon.calibration)
    for i in range(3):
        for j in range(3):
            assert stored_S[i][j] == pytest.approx(truth["S_true"][i][j], abs=1e-3)
            assert stored_S[i][j] == pytest.approx(S[3 * i + j], abs=1e-12)
        assert stored_O[i] == pytest.approx(truth["O_true"][i], abs=0.01)
    assert float(fields["scale"]) == pytest.approx(truth["scale"], rel=1e-9)
    # ... made at the emulated die's temperature (issue 16), read from the buffer.
    assert float(fields["temperature"]) == pytest.approx(truth["thermal"]["ambient_c"], abs=0.01)

    # ... and is in effect at once, announced with PropertiesChanged.
    assert client.sensor_property("Calibrated") is True
    assert client.sensor_property("Matrix") == pytest.approx(S, abs=1e-12)
    assert client.sensor_property("Offset") == pytest.approx(O, abs=1e-12)
    assert client.sensor_property("CalibratedAt") > 0
    assert client.sensor_property("Gravity") == pytest.approx(g)
    wait_until(lambda: any(c.get("Calibrated") is True for _, c in client.changes),
               "PropertiesChanged(Calibrated)")

    # Live readings at orientations the fit never saw.
    readings = Readings(daemon.socket)
    try:
        assert readings.hello["calibrated"] is True
        for direction in held_out_directions(6):
            hold(emu, direction)
            readings.accel(10)  # skip what was queued before the move
            mean = readings.mean(100)
            error = math.sqrt(sum((mean[k] - g * direction[k]) ** 2 for k in range(3)))
            assert error < TOLERANCE, "held-out %s: error %.5f m/s^2" % (direction, error)
    finally:
        readings.close()

    # GetReading applies the same calibration.
    hold(emu, [0, 0, 1])
    corrected, raw, _ = client.sensor.GetReading()
    assert list(corrected) != list(raw)


def test_twelve_poses_captured_automatically_report_leave_one_out(client, emu, truth):
    """auto: the person only moves the board; each pose is captured once it
    rests where the wizard asked.  Twelve poses leave room for an honest
    accuracy estimate: leave-one-out."""
    # Two seconds per pose: auto capture keeps the second of stillness that
    # triggered it, so Progress starts half way and is seen moving.
    client.start(poses=dbus.UInt32(12), seconds=dbus.Double(2.0),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(True))
    assert client.wizard_property("PoseCount") == 12
    for pose in range(1, 13):
        wait_until(lambda: client.wizard_property("Pose") == pose, "pose %d to be asked" % pose)
        # Carried from the last pose to this one, as a hand does.
        emu.shake(2.0)
        time.sleep(1.0)
        hold(emu, [float(v) for v in client.wizard.DescribePose(dbus.UInt32(pose))[2]])
        wait_until(lambda: [pose] in client.signals_named("PoseCaptured"),
                   "pose %d to be captured by itself" % pose)
    wait_until(lambda: client.wizard_property("State") == "review", "review")
    assert any(0 < args[0] < 1 for args in client.signals_named("Progress"))
    report = json.loads(str(client.wizard.Fit()["report"]))
    assert float(report["loo_rms"]) < TOLERANCE
    assert float(report["loo_max"]) >= float(report["loo_rms"])
    ok, _ = wait_until(lambda: client.signals_named("Finished"), "Finished")[-1]
    assert ok is True
    client.wizard.Cancel()


def test_a_moving_wrong_or_repeated_pose_is_rejected_with_its_reason(client, emu, truth):
    client.start(poses=dbus.UInt32(9), seconds=dbus.Double(1.0),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
    first = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(1))[2]]
    second = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(2))[2]]
    third = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(3))[2]]

    # Moving: the board is shaken while pose 1 is captured.
    emu.orient(*first)
    emu.shake(2.0)
    time.sleep(SETTLE)
    rejected = len(client.signals_named("PoseRejected"))
    client.wizard.Capture(dbus.UInt32(1))
    wait_until(lambda: len(client.signals_named("PoseRejected")) > rejected, "a rejection")
    pose, reason = client.signals_named("PoseRejected")[-1]
    assert pose == 1 and reason
    assert client.wizard_property("LastError") == reason
    assert client.wizard_property("State") == "waiting"
    assert client.wizard_property("Pose") == 1  # asked again

    # Still, it is accepted.
    assert capture(client, emu, 1) == ("captured", None)

    # Not the pose asked for: pose 2 is asked, the board is in pose 3.
    outcome, (pose, reason) = capture(client, emu, 2, direction=third)
    assert outcome == "rejected" and pose == 2 and reason

    # Repeated: pose 1 once more, by number and by detection.
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.Capture(dbus.UInt32(1))
    assert e.value.get_dbus_name() == ERROR + "Rejected"
    outcome, rejection = capture(client, emu, 0, direction=first)
    assert outcome == "rejected" and rejection[1], rejection

    # The run goes on: pose 2 held properly is accepted.
    assert capture(client, emu, 2, direction=second) == ("captured", None)
    client.wizard.Cancel()
    ok, message = wait_until(lambda: client.signals_named("Finished"), "Finished")[-1]
    assert ok is False and message


def test_the_last_error_lasts_until_the_next_session_starts(client, emu, truth):
    """Issue 14: a rejection's reason stays in LastError after the session
    is cancelled (status says how the last session ended), and is gone the
    moment the next session starts, before anything else happens."""
    client.start(poses=dbus.UInt32(9), seconds=dbus.Double(1.0),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
    third = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(3))[2]]
    outcome, (pose, reason) = capture(client, emu, 1, direction=third)
    assert outcome == "rejected" and reason
    client.wizard.Cancel()
    assert client.wizard_property("State") == "idle"
    assert client.wizard_property("LastError") == reason
    changes = len(client.changes)
    client.start(auto=dbus.Boolean(False))
    assert client.wizard_property("LastError") == ""
    wait_until(lambda: any(c.get("LastError") == "" for _, c in client.changes[changes:]),
               "PropertiesChanged(LastError)")
    client.wizard.Cancel()


def test_save_to_a_read_only_store_keeps_the_old_calibration(client, emu, truth, daemon):
    ensure_saved(client, emu, truth, daemon)
    with open(daemon.calibration) as f:
        before = f.read()
    matrix = client.sensor_property("Matrix")
    store = os.path.dirname(daemon.calibration)
    # A read-only bind mount: root ignores file modes, not a read-only mount.
    subprocess.run(["mount", "--bind", store, store], check=True)
    try:
        subprocess.run(["mount", "-o", "remount,bind,ro", store], check=True)
        run_poses(client, emu, truth)
        client.wizard.Fit()
        with pytest.raises(dbus.DBusException) as e:
            client.wizard.Save()
        assert e.value.get_dbus_name() == ERROR + "StoreFailed"
        assert daemon.calibration in e.value.get_dbus_message()
        # The previous calibration is still stored and in effect, and the
        # session is kept so that the caller may retry or export.
        assert client.sensor_property("Matrix") == matrix
        assert client.sensor_property("Calibrated") is True
        assert client.wizard_property("State") == "review"
        with pytest.raises(dbus.DBusException) as e:
            client.sensor.Reset()
        assert e.value.get_dbus_name() == ERROR + "StoreFailed"
        assert client.sensor_property("Calibrated") is True
    finally:
        subprocess.run(["umount", store], check=True)
    with open(daemon.calibration) as f:
        assert f.read() == before
    assert daemon.alive()
    client.wizard.Cancel()


def test_export_capture_writes_into_the_callers_file_only(client, emu, truth, daemon):
    client.start(poses=dbus.UInt32(9), seconds=dbus.Double(1.0),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
    assert capture(client, emu, 1) == ("captured", None)
    # The caller opens the file and hands it over: the daemon opens no path.
    path = os.path.join(daemon.directory, "capture.json")
    with open(path, "x") as f:
        client.wizard.ExportCapture(dbus.types.UnixFd(f))
    with open(path) as f:
        doc = json.load(f)
    assert doc["format"] == "accelcal-capture/1"
    assert len(doc["poses"]) == 1 and doc["poses"][0]["samples"]
    assert doc["scale"] == pytest.approx(truth["scale"])
    # Not a regular file open for writing: refused, and the daemon goes on.
    # (A pipe nobody reads would stall a daemon that wrote into it.)
    reader, writer = os.pipe()
    try:
        with pytest.raises(dbus.DBusException) as e:
            client.wizard.ExportCapture(dbus.types.UnixFd(writer))
        assert e.value.get_dbus_name() == ERROR + "InvalidArgs"
    finally:
        os.close(reader)
        os.close(writer)
    with open(path) as f:
        with pytest.raises(dbus.DBusException) as e:
            client.wizard.ExportCapture(dbus.types.UnixFd(f))
        assert e.value.get_dbus_name() == ERROR + "InvalidArgs"
    # A path is no longer an argument.
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.ExportCapture(path)
    assert client.wizard_property("Owner") == client.unique_name()
    client.wizard.Cancel()


def test_reset_returns_to_identity(client, emu, truth, daemon):
    ensure_saved(client, emu, truth, daemon)
    client.sensor.Reset()
    assert not os.path.exists(daemon.calibration)
    assert client.sensor_property("Calibrated") is False
    assert client.sensor_property("Matrix") == [1, 0, 0, 0, 1, 0, 0, 0, 1]
    corrected, raw, _ = client.sensor.GetReading()
    assert list(corrected) == list(raw)


@pytest.mark.parametrize("delay", [0.0, 0.0005, 0.002, 0.01])
def test_kill_9_during_save_never_leaves_a_torn_file(bus, emu, truth, daemon, delay):
    """SIGKILL lands before, during or after the write: the store holds the
    old calibration or the new one, complete, and the daemon loads it."""
    client = Client(bus.address)
    try:
        ensure_saved(client, emu, truth, daemon)
        with open(daemon.calibration) as f:
            old = f.read()
        run_poses(client, emu, truth)
        client.wizard.Fit()
        client.wizard.Save(reply_handler=lambda: None, error_handler=lambda e: None)
        time.sleep(delay)
        daemon.process.send_signal(signal.SIGKILL)
        daemon.process.wait(timeout=20)
    finally:
        client.close()
    with open(daemon.calibration) as f:
        now = f.read()
    # Whichever it is, it is whole: the old text exactly, or a new record
    # that parses completely.
    if now != old:
        assert now.endswith("\n") and "S.row2" in now and "[metrics]" in now, now
    S, O, _ = read_store(daemon.calibration)
    for i in range(3):
        assert S[i][i] == pytest.approx(truth["S_true"][i][i], abs=1e-3)
    leftovers = [n for n in os.listdir(os.path.dirname(daemon.calibration))
                 if n != os.path.basename(daemon.calibration)]
    # A restarted daemon loads it as valid.
    restart_calibrated(daemon, bus.address)
    # The history (issue 14) is written the same way: each entry whole.
    history = [n for n in leftovers if n.startswith("history.") and n.endswith(".conf")]
    for name in history:
        read_store(os.path.join(os.path.dirname(daemon.calibration), name))
    assert not [n for n in leftovers if not n.startswith(".") and n not in history], leftovers


def loop_mount(image, target):
    """mount -o loop, inside the emulator's private /dev (a tmpfs with the
    usual nodes only): the loop nodes it needs are made first."""
    if not os.path.exists("/dev/loop-control"):
        os.mknod("/dev/loop-control", 0o600 | stat.S_IFCHR, os.makedev(10, 237))
    free = subprocess.run(["losetup", "-f"], capture_output=True, text=True,
                          check=True).stdout.strip()
    if not os.path.exists(free):
        os.mknod(free, 0o600 | stat.S_IFBLK, os.makedev(7, int(free[len("/dev/loop"):])))
    subprocess.run(["mount", "-o", "loop=" + free, image, target], check=True)


@contextlib.contextmanager
def store_on_its_own_filesystem(daemon, workdir):
    """The daemon's store directory on a small ext4 of its own, so that the
    test can freeze it (fsfreeze): a Save then stays in progress, its write
    blocked, for as long as the test needs.  The store's files are carried
    over; the daemon is restarted around the mount."""
    image = os.path.join(workdir, "store.img")
    store = os.path.dirname(daemon.calibration)
    subprocess.run(["truncate", "-s", "16M", image], check=True)
    subprocess.run(["mkfs.ext4", "-q", "-F", image], check=True)
    daemon.stop()
    kept = {n: open(os.path.join(store, n), "rb").read() for n in os.listdir(store)
            if os.path.isfile(os.path.join(store, n))}
    loop_mount(image, store)
    try:
        for name, data in kept.items():
            with open(os.path.join(store, name), "wb") as f:
                f.write(data)
        daemon.start()
        yield store
    finally:
        subprocess.run(["fsfreeze", "-u", store], capture_output=True)
        daemon.stop()
        subprocess.run(["umount", store], check=True)
        os.unlink(image)
        daemon.start()


@contextlib.contextmanager
def frozen(store):
    subprocess.run(["fsfreeze", "-f", store], check=True)
    try:
        yield
    finally:
        subprocess.run(["fsfreeze", "-u", store], check=True)


def dbus_error(call):
    try:
        call()
    except dbus.DBusException as e:
        return e.get_dbus_name()
    return None


def test_while_a_save_is_written_no_session_starts_and_its_end_touches_only_its_own(
        bus, emu, truth, daemon, workdir):
    """Issue 15: a Save in progress.  Its owner's Start (which used to be
    accepted, then orphaned by the Save's completion) and anyone else's get
    Busy; if the owner leaves during the write, the next caller still waits
    for it, then gets a session that the completion leaves alone; the log
    names the caller who asked for the Save."""
    with store_on_its_own_filesystem(daemon, workdir) as store:
        owner = Client(bus.address)
        other = Client(bus.address)
        try:
            # The owner stays.
            run_poses(owner, emu, truth)
            owner.wizard.Fit()
            replies = []
            with frozen(store):
                owner.wizard.Save(reply_handler=lambda: replies.append("ok"),
                                  error_handler=lambda e: replies.append(e.get_dbus_name()))
                time.sleep(0.5)
                assert not replies  # still writing
                assert dbus_error(lambda: owner.start(g=dbus.Double(truth["gravity"]))) == \
                    ERROR + "Busy"
                assert dbus_error(lambda: other.start(g=dbus.Double(truth["gravity"]))) == \
                    ERROR + "Busy"
                assert dbus_error(owner.wizard.Cancel) == ERROR + "Busy"
            wait_until(lambda: replies, "the Save's reply")
            assert replies == ["ok"]
            assert owner.wizard_property("State") == "idle"
            assert owner.wizard_property("Owner") == ""

            # The owner leaves while its Save is written.
            run_poses(owner, emu, truth)
            owner.wizard.Fit()
            saver = owner.unique_name()
            with frozen(store):
                owner.wizard.Save(reply_handler=lambda: None, error_handler=lambda e: None)
                time.sleep(0.5)
                owner.close()
                wait_until(lambda: other.wizard_property("Owner") == "", "the session to end")
                assert dbus_error(lambda: other.start(g=dbus.Double(truth["gravity"]))) == \
                    ERROR + "Busy"
            wait_until(lambda: "saved by %s (its session had already ended)" % saver
                       in daemon.log_text(), "the Save to complete")
            other.start(g=dbus.Double(truth["gravity"]))
            time.sleep(0.5)
            assert other.wizard_property("Owner") == other.unique_name()
            assert other.wizard_property("State") == "waiting"
            other.wizard.Cancel()
        finally:
            other.close()
            owner.close()


def corrected_error_mg(readings, g, direction):
    """| |A| - g | at one orientation, mg, over 200 readings."""
    readings.accel(10)  # what was queued before the move
    mean = readings.mean(200)
    return abs(math.sqrt(sum(v * v for v in mean)) - g) / 9.80665e-3


def test_thermal_drift_is_stored_and_corrects_a_warm_board(emu, truth, daemon):
    """A board 15 degC above its calibration drifts by up to 13.5 mg
    (0.5, -0.5, 0.9 mg/degC); with the drift stored through SetThermalDrift
    (the O(T) calib-wizard thermal fits) the corrected readings are back to
    the calibration's own accuracy at its temperature, within 0.5 mg at each
    orientation.  Empty coefficients remove it again."""
    # Its own connection: the daemon restarts in the middle, with a new
    # unique name.
    client = Client(daemon.bus.address)
    ensure_saved(client, emu, truth, daemon)
    g = truth["gravity"]
    calibrated_at = client.sensor_property("CalibrationTemperature")
    assert calibrated_at == pytest.approx(truth["thermal"]["ambient_c"], abs=0.05)
    drift_mg = [0.5, -0.5, 0.9]
    c1 = [d * 9.80665e-3 for d in drift_mg]  # m/s^2 per degC, as the emulator drifts
    directions = ([0, 0, 1], [1, 0, 0], [0, -0.7071, 0.7071])
    emu.temperature("drift", *drift_mg)
    emu.temperature("sensitivity", 0)
    readings = Readings(daemon.socket)
    try:
        # The calibration's own error at these orientations (a 1 s per pose
        # session: a few tenths of a mg), what compensation restores.
        baseline = []
        for direction in directions:
            hold(emu, direction)
            baseline.append(corrected_error_mg(readings, g, direction))
        emu.temperature("set", calibrated_at + 15)
        wait_until(lambda: client.sensor_property("Temperature") > calibrated_at + 14.9,
                   "the die at +15 degC")
        uncompensated = []
        for direction in directions:
            hold(emu, direction)
            uncompensated.append(corrected_error_mg(readings, g, direction))
        assert max(uncompensated) > 3, uncompensated

        client.sensor.SetThermalDrift(dbus.Double(calibrated_at), dbus.Double(calibrated_at - 5),
                                      dbus.Double(calibrated_at + 20),
                                      dbus.Array(c1, signature="d"),
                                      dbus.Array([0.0, 0.0, 0.0], signature="d"))
        _, _, fields = read_store(daemon.calibration)
        assert [float(v) for v in fields["c1"].split()] == pytest.approx(c1, rel=1e-15)
        compensated = []
        for direction in directions:
            hold(emu, direction)
            compensated.append(corrected_error_mg(readings, g, direction))
        assert all(c < b + 0.5 for b, c in zip(baseline, compensated)), \
            (baseline, uncompensated, compensated)

        # Kept across a restart (the store's [thermal] section)...
        readings.close()
        restart_calibrated(daemon, daemon.bus.address)
        client.close()
        client = Client(daemon.bus.address)
        readings = Readings(daemon.socket)
        hold(emu, directions[0])
        assert corrected_error_mg(readings, g, directions[0]) < baseline[0] + 0.5, baseline
        # ... and removed by empty coefficients.
        client.sensor.SetThermalDrift(dbus.Double(0), dbus.Double(0), dbus.Double(0),
                                      dbus.Array([], signature="d"), dbus.Array([], signature="d"))
        with pytest.raises(dbus.DBusException) as e:
            client.sensor.SetThermalDrift(dbus.Double(25), dbus.Double(20), dbus.Double(40),
                                          dbus.Array([1.0, 0, 0], signature="d"),
                                          dbus.Array([0.0, 0, 0], signature="d"))
        assert dbus_error_name(e) == ERROR + "InvalidArgs"
        assert "c1" not in read_store(daemon.calibration)[2]
        hold(emu, directions[0])
        assert corrected_error_mg(readings, g, directions[0]) > 3
    finally:
        readings.close()
        client.close()
        thermal = truth["thermal"]
        emu.temperature("drift", *thermal["offset_drift_mg_per_c"])
        emu.temperature("sensitivity", thermal["sensitivity_drift_ppm_per_c"])
        emu.temperature("set", thermal["ambient_c"])
