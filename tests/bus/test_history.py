# SPDX-License-Identifier: LGPL-2.1-or-later
"""The calibration history over D-Bus (issue 14): every saved calibration is
kept, the last `history` of them; Restore makes one current again; Reset
keeps the calibration it removes; a file in the history that is not a
calibration is skipped and said, never fatal.  Real calibrations of the
emulated MPU6050, and restarts of the daemon in between."""

import os
import stat

import dbus
import pytest

from accelcal_bus import ERROR, Client, EmuClient, python, wait_until
from daemon_fixtures import running_daemon
from test_calibration import run_poses

HISTORY = 2  # --history: small, so that three saves show the oldest go


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    with running_daemon(bus, workdir, extra=["--history", str(HISTORY)]) as d:
        yield d


@pytest.fixture(scope="module")
def saved(bus, daemon, truth):
    """Three calibrations saved one after another; their ids, oldest first."""
    ids = []
    with EmuClient() as emu:
        c = Client(bus.address)
        try:
            for _ in range(3):
                run_poses(c, emu, truth)
                c.wizard.Fit()
                c.wizard.Save()
                ids.append(c.sensor_property("CalibrationId"))
        finally:
            c.close()
        emu.still()
        emu.orient(0, 0, 1)
    return ids


def history(client):
    entries, skipped = client.sensor.ListHistory()
    return [python(e) for e in entries], [str(s) for s in skipped]


def store_dir(daemon):
    return os.path.dirname(daemon.calibration)


def test_the_last_saves_are_kept_newest_first_with_their_metrics(client, daemon, saved):
    entries, skipped = history(client)
    assert skipped == []
    # --history 2: the oldest of three went.
    assert [e["id"] for e in entries] == [saved[2], saved[1]]
    assert [e["current"] for e in entries] == [True, False]
    newest = entries[0]
    assert newest["matrix"] == client.sensor_property("Matrix")
    assert newest["offset"] == client.sensor_property("Offset")
    assert newest["created"] == client.sensor_property("CalibratedAt")
    assert newest["method"] == "gauss-newton/9" and newest["device"] == "mpu6050"
    assert newest["metrics"]["residual_rms"] > 0
    # The emulated die has a temperature channel: the record carries it.
    assert 0 < newest["temperature"] < 85
    assert sorted(os.listdir(store_dir(daemon))) == sorted(
        ["calibration.conf"] + ["history.%s.conf" % i for i in saved[1:]])


@pytest.fixture
def before_restart(bus, daemon):
    """A client for the daemon that the test restarts (python-dbus binds a
    proxy to the daemon's unique name, gone with it)."""
    c = Client(bus.address)
    yield c
    c.close()


def test_restore_makes_an_older_one_current_and_survives_a_restart(bus, before_restart, daemon,
                                                                    saved):
    client = before_restart
    older = history(client)[0][1]
    client.sensor.Restore(saved[1])
    assert client.sensor_property("CalibrationId") == saved[1]
    assert client.sensor_property("Matrix") == older["matrix"]
    corrected, raw, _ = client.sensor.GetReading()
    assert list(corrected) != list(raw)

    daemon.stop()
    daemon.start()
    c = Client(bus.address)
    try:
        assert c.sensor_property("CalibrationId") == saved[1]
        assert c.sensor_property("Matrix") == older["matrix"]
        entries, _ = history(c)
        assert [(e["id"], e["current"]) for e in entries] == [(saved[2], False), (saved[1], True)]
        # Back to the newest, by a prefix of its id.
        c.sensor.Restore(saved[2][:8])
        assert c.sensor_property("CalibrationId") == saved[2]
    finally:
        c.close()


def test_reset_keeps_the_calibration_and_restore_undoes_it(bus, before_restart, daemon, saved):
    client = before_restart
    client.sensor.Reset()
    assert client.sensor_property("Calibrated") is False
    assert not os.path.exists(daemon.calibration)
    daemon.stop()
    daemon.start()
    c = Client(bus.address)
    try:
        assert c.sensor_property("Calibrated") is False
        entries, _ = history(c)
        assert [(e["id"], e["current"]) for e in entries] == [(saved[2], False), (saved[1], False)]
        c.sensor.Restore(saved[2])
        assert c.sensor_property("Calibrated") is True
        assert c.sensor_property("CalibrationId") == saved[2]
    finally:
        c.close()


def test_an_unknown_or_ambiguous_id_is_refused_and_changes_nothing(client, saved):
    before = client.sensor_property("CalibrationId")
    for wanted, text in [("f" * 32, "No calibration '%s' in the history" % ("f" * 32)),
                         ("", "give the id of a calibration in the history")]:
        with pytest.raises(dbus.DBusException) as e:
            client.sensor.Restore(wanted)
        assert e.value.get_dbus_name() == ERROR + "InvalidArgs"
        assert text in e.value.get_dbus_message()
    assert client.sensor_property("CalibrationId") == before


def test_reset_and_restore_are_busy_while_another_caller_owns_a_session(bus, client, saved):
    owner = Client(bus.address)
    try:
        owner.start(auto=dbus.Boolean(False))
        for call in (lambda: client.sensor.Reset(), lambda: client.sensor.Restore(saved[1])):
            with pytest.raises(dbus.DBusException) as e:
                call()
            assert e.value.get_dbus_name() == ERROR + "Busy"
            assert "a calibration is in progress, owned by " + owner.unique_name() in \
                e.value.get_dbus_message()
        assert client.sensor_property("CalibrationId") == saved[2]
        # The owner itself may.
        owner.sensor.Restore(saved[1])
        assert client.sensor_property("CalibrationId") == saved[1]
        owner.wizard.Cancel()
    finally:
        owner.close()
    wait_until(lambda: client.wizard_property("State") == "idle", "the session to end")
    client.sensor.Restore(saved[2])


def test_hostile_history_files_are_skipped_with_a_clear_message(bus, before_restart, daemon,
                                                               saved):
    client = before_restart
    d = store_dir(daemon)
    os.symlink("/etc/passwd", os.path.join(d, "history.link.conf"))
    os.mkfifo(os.path.join(d, "history.fifo.conf"))
    with open(os.path.join(d, "history.huge.conf"), "w") as f:
        f.write("#" * (1 << 20))
    with open(os.path.join(d, "history.garbage.conf"), "wb") as f:
        f.write(b"\x00\xff[calibration]\nformat = nonsense\n")
    try:
        entries, skipped = history(client)
        assert [e["id"] for e in entries] == [saved[2], saved[1]]
        assert len(skipped) == 4, skipped
        text = "\n".join(skipped)
        assert "history.link.conf: a symbolic link (not followed)" in text
        assert "history.fifo.conf: a FIFO, not a regular file" in text
        assert "history.huge.conf: 1048576 bytes, larger than 65536" in text
        assert "history.garbage.conf" in text
        # Restore and a restart are not disturbed by them, nor are they removed.
        client.sensor.Restore(saved[1])
        daemon.stop()
        daemon.start()
        c = Client(bus.address)
        try:
            assert c.sensor_property("CalibrationId") == saved[1]
            assert len(history(c)[1]) == 4
            c.sensor.Restore(saved[2])
        finally:
            c.close()
        assert stat.S_ISFIFO(os.lstat(os.path.join(d, "history.fifo.conf")).st_mode)
        assert os.path.islink(os.path.join(d, "history.link.conf"))
        assert "Skipping a history entry" in daemon.log_text()
    finally:
        for name in ("link", "fifo", "huge", "garbage"):
            os.unlink(os.path.join(d, "history.%s.conf" % name))
