# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard history, restore and reset against accelcald on the emulated
MPU6050 (issue 14): reset asks first and can be undone, a session someone
else runs blocks it, and the history survives a restart of the daemon."""

import json
import os
import pty
import re
import select
import sys
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from harness import wizard  # noqa: E402


def calibrate(bus, truth):
    result = harness.calibrate(bus, truth, "--json")
    return json.loads(result.stdout[result.stdout.index("\n{") + 1:])["calibration_id"]


def history(bus):
    result = wizard(bus, "history", "--json")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def in_terminal(bus, *args, answer):
    """calib-wizard ARGS on a terminal of its own (a pty, its controlling
    one); types `answer` once it asked.  Returns (exit status, screen)."""
    harness.ensure_ptys()
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(harness.WIZARD, [harness.WIZARD, "--bus", bus.address, *args])
    screen = b""
    answered = False
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(fd, 4096)
            except OSError:
                break
            if not chunk:
                break
            screen += chunk
        if not answered and b"[y/N]" in screen:
            os.write(fd, answer.encode())
            answered = True
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    return os.waitstatus_to_exitcode(status), screen.decode(errors="replace")


def test_an_empty_history_says_how_it_fills(setup):
    bus, *_ = setup
    result = wizard(bus, "history")
    assert result.returncode == 0, result.stderr
    assert "No calibration in the history yet" in result.stdout
    assert history(bus) == {"history": [], "skipped": []}
    nothing = wizard(bus, "reset")
    assert nothing.returncode == 0
    assert "No calibration was in use: readings stay uncalibrated" in nothing.stdout


def test_reset_asks_on_a_terminal_and_no_keeps_the_calibration(setup):
    bus, daemon, truth, _ = setup
    first = calibrate(bus, truth)
    status, screen = in_terminal(bus, "reset", answer="n")
    assert status == 7, screen
    assert re.search(r"Reset calibration %s made .* UTC\? Readings become uncalibrated; it "
                     r"stays in the history \('calib-wizard restore %s' undoes this\)\. \[y/N\]"
                     % (first[:12], first[:12]), screen), screen
    assert "Nothing reset." in screen
    assert json.loads(wizard(bus, "show", "--json").stdout)["id"] == first

    # No terminal and no --yes: the question on stderr, the answer a line of stdin.
    refused = wizard(bus, "reset", input="")
    assert refused.returncode == 7 and "Nothing reset." in refused.stderr
    assert "[y/N]" in refused.stderr and refused.stdout == ""
    assert json.loads(wizard(bus, "show", "--json").stdout)["id"] == first


def test_reset_then_restore_across_a_daemon_restart(setup):
    bus, daemon, truth, _ = setup
    first = json.loads(wizard(bus, "show", "--json").stdout)["id"]
    second = calibrate(bus, truth)
    entries = history(bus)["history"]
    assert [(e["id"], e["current"]) for e in entries] == [(second, True), (first, False)]
    assert entries[0]["metrics"]["residual_rms"] > 0
    assert entries[0]["method"] == "gauss-newton/9"
    assert 0 < entries[0]["temperature_c"] < 85
    assert len(entries[0]["S"]) == 3 and len(entries[0]["O"]) == 3

    status, screen = in_terminal(bus, "reset", answer="y")
    assert status == 0, screen
    assert ("Calibration %s removed: readings are now uncalibrated (counts x scale). "
            "'calib-wizard restore %s' brings it back." % (second[:12], second[:12])) in screen
    assert json.loads(wizard(bus, "show", "--json").stdout)["calibrated"] is False

    daemon.stop()
    daemon.start()
    human = wizard(bus, "history")
    assert human.returncode == 0, human.stderr
    assert "2 calibrations kept, newest first (* in use):" in human.stdout
    assert re.search(r"^    %s  \d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC  gauss-newton/9 +\d+\.\d\d mg"
                     % second[:12], human.stdout, re.M), human.stdout
    assert "*" not in human.stdout.split("\n", 2)[2]
    assert "Make one the calibration in use: calib-wizard restore ID" in human.stdout

    restored = wizard(bus, "restore", first[:12])
    assert restored.returncode == 0, restored.stderr
    assert ("Calibration %s restored: it is in use now; the one it replaced stays in the "
            "history." % first) in restored.stdout
    assert json.loads(wizard(bus, "show", "--json").stdout)["id"] == first
    daemon.stop()
    daemon.start()
    assert json.loads(wizard(bus, "show", "--json").stdout)["id"] == first
    assert [e["current"] for e in history(bus)["history"]] == [False, True]

    unknown = wizard(bus, "restore", "ffffffff")
    assert unknown.returncode == 2
    assert "No calibration 'ffffffff' in the history (calib-wizard history lists them)" in \
        unknown.stderr


def test_reset_and_restore_are_refused_while_someone_else_runs_the_wizard(setup):
    bus, *_ = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)["id"]
    with harness.waiting_run(bus):
        for args in (["reset", "--yes"], ["restore", before]):
            refused = wizard(bus, *args)
            assert refused.returncode == 6, refused.stderr
            assert "another calibration is in progress" in refused.stderr
            assert "a calibration is in progress, owned by" in refused.stderr
    assert json.loads(wizard(bus, "show", "--json").stdout)["id"] == before


def test_restore_needs_authorization(setup):
    bus, *_ = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)["id"]
    result = wizard(bus, "restore", before, user=65534)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "not authorized" in result.stderr and "io.accelcal.calibrate" in result.stderr
    # Reading the history is open to everyone.
    assert wizard(bus, "history", user=65534).returncode == 0


def test_hostile_history_files_are_skipped_and_said(setup):
    bus, daemon, _, directory = setup
    fifo = os.path.join(directory, "history.fifo.conf")
    link = os.path.join(directory, "history.link.conf")
    os.mkfifo(fifo)
    os.symlink("/etc/shadow", link)
    try:
        result = wizard(bus, "history", timeout=30)
        assert result.returncode == 0, result.stderr
        assert "2 calibrations kept" in result.stdout
        assert re.search(r"calib-wizard: skipped a history file: Failed to read \S+"
                         r"history.fifo.conf: a FIFO, not a regular file", result.stderr)
        assert re.search(r"calib-wizard: skipped a history file: Failed to open \S+"
                         r"history.link.conf: a symbolic link \(not followed\)", result.stderr)
        assert len(history(bus)["skipped"]) == 2
    finally:
        os.unlink(fifo)
        os.unlink(link)


def test_show_format_writes_the_calibration_in_use_for_other_tools(setup):
    """Issue 14: ardupilot, px4 and imu_tk parameters of the calibration in
    use, each with its caveat; json is show --json."""
    bus, *_ = setup
    shown = json.loads(wizard(bus, "show", "--json").stdout)
    assert shown["calibrated"] is True
    S, O = shown["S"], shown["O"]

    ardupilot = wizard(bus, "show", "--format", "ardupilot")
    assert ardupilot.returncode == 0, ardupilot.stderr
    values = dict(line.split() for line in ardupilot.stdout.splitlines()
                  if line and not line.startswith("#"))
    assert sorted(values) == ["INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z",
                              "INS_ACCSCAL_X", "INS_ACCSCAL_Y", "INS_ACCSCAL_Z"]
    for i, axis in enumerate("XYZ"):
        assert float(values["INS_ACCOFFS_" + axis]) == pytest.approx(O[i], rel=1e-8)
        assert float(values["INS_ACCSCAL_" + axis]) == pytest.approx(S[i][i], rel=1e-8)
    assert "# accelcal calibration %s of mpu6050" % shown["id"] in ardupilot.stdout
    assert re.search(r"# Caveat: ArduPilot scales each axis on its own \(diagonal scale only\): "
                     r"S's cross-axis terms are dropped, which moves readings by up to "
                     r"\d+\.\d\d mg", ardupilot.stdout)

    px4 = wizard(bus, "show", "--format", "px4")
    assert px4.returncode == 0, px4.stderr
    rows = [line.split("\t") for line in px4.stdout.splitlines()
            if line and not line.startswith("#")]
    params = {name: float(value) for _, _, name, value, kind in rows}
    assert {kind for *_, kind in rows} == {"9"}
    for i, axis in enumerate("XYZ"):
        assert params["CAL_ACC0_%sOFF" % axis] == pytest.approx(O[i], rel=1e-8)
        assert params["CAL_ACC0_%sSCALE" % axis] == pytest.approx(S[i][i], rel=1e-8)
    assert "CAL_ACC0_ID" in px4.stdout and "diagonal scale only" in px4.stdout

    imu_tk = wizard(bus, "show", "--format", "imu_tk")
    assert imu_tk.returncode == 0, imu_tk.stderr
    numbers = [float(v) for v in imu_tk.stdout.split()]
    assert len(numbers) == 21
    T = [numbers[0:3], numbers[3:6], numbers[6:9]]
    K = [numbers[9], numbers[13], numbers[17]]
    for i in range(3):
        for j in range(3):
            assert T[i][j] * K[j] == pytest.approx(S[i][j], rel=1e-7, abs=1e-12)
        assert numbers[18 + i] == pytest.approx(O[i], rel=1e-8)
    assert "calib-wizard: caveat: imu_tk: the misalignment is imu_tk's general form" in \
        imu_tk.stderr
    assert "feed imu_tk readings in m/s^2, not raw counts" in imu_tk.stderr

    assert json.loads(wizard(bus, "show", "--format", "json").stdout) == shown
    both = wizard(bus, "show", "--json", "--format", "px4")
    assert both.returncode == 2
    wrong = wizard(bus, "show", "--format", "mavlink")
    assert wrong.returncode == 2 and "mavlink" in wrong.stderr

    wizard(bus, "reset", "--yes")
    try:
        nothing = wizard(bus, "show", "--format", "px4")
        assert nothing.returncode == 1
        assert "No calibration in use: nothing to export." in nothing.stderr
    finally:
        assert wizard(bus, "restore", shown["id"]).returncode == 0
