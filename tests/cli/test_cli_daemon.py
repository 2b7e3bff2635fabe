# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard against accelcald on the emulated MPU6050, over a private bus.

Runs under tests/emulator/emulated-mpu6050.  The person is simulated by
play_person.py, which turns the board only when calib-wizard's output asks.
"""

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from harness import wizard  # noqa: E402
from person import Person  # noqa: E402

from harness import play  # noqa: E402


def check_close_to_truth(report, truth):
    # The emulated sensor's true S and O are what a correct calibration recovers.
    for i in range(3):
        assert report["O"][i] == pytest.approx(truth["O_true"][i], abs=0.02)
        for j in range(3):
            assert report["S"][i][j] == pytest.approx(truth["S_true"][i][j], abs=3e-3)


def test_status_describes_the_sensor_and_the_idle_wizard(setup):
    bus, daemon, truth, _ = setup
    result = wizard(bus, "status", "--json")
    assert result.returncode == 0, result.stderr
    status = json.loads(result.stdout)
    assert status["sensor"]["state"] == "streaming"
    assert status["sensor"]["device"] == "mpu6050"
    assert status["sensor"]["scale"] == pytest.approx(truth["scale"])
    assert status["sensor"]["readings_socket"] == daemon.socket_path
    assert status["wizard"]["state"] == "idle"
    human = wizard(bus, "status")
    assert human.returncode == 0
    assert "mpu6050" in human.stdout and "streaming" in human.stdout
    assert "Wizard:      idle" in human.stdout
    # Bare calib-wizard is status; --json=short is one line.
    bare = wizard(bus)
    assert bare.returncode == 0 and bare.stdout == human.stdout
    short = wizard(bus, "--json=short")
    assert short.returncode == 0 and short.stdout.count("\n") == 1
    assert json.loads(short.stdout)["wizard"]["state"] == "idle"
    unknown = wizard(bus, "dance")
    assert unknown.returncode == 2
    assert unknown.stderr == "calib-wizard: unknown command 'dance'; see calib-wizard --help\n"


def test_show_before_any_calibration_says_raw(setup):
    bus, *_ = setup
    wizard(bus, "reset")
    result = wizard(bus, "show", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["calibrated"] is False
    assert "No calibration in use" in wizard(bus, "show").stdout


def test_non_interactive_run_calibrates_saves_and_show_prints_it(setup):
    bus, daemon, truth, directory = setup
    capture = os.path.join(directory, "capture.json")
    result = play(bus, "--yes", "--json", "--seconds", "1", "--g", repr(truth["gravity"]),
                  "--export", capture)
    assert result.returncode == 0, result.stdout + result.stderr + daemon.read_log()
    # What the person saw (the player passes it through, stderr too), then the JSON.
    out = json.loads(result.stdout[result.stdout.index("\n{") + 1:])
    assert out["status"] == "ok" and out["saved"] is True
    report = out["report"]
    assert len(report["poses"]) == 9
    assert "loo_rms" not in report  # nine poses: no accuracy figure invented
    assert report["g"] == pytest.approx(truth["gravity"])
    check_close_to_truth(report, truth)
    assert out["change"]["against"] == "raw"
    # Not a terminal: plain lines, no escape sequences (colour, cursor movement).
    assert "\x1b" not in result.stdout
    # The g, and where it comes from, before the first pose.
    said = "Gravity: %.5f m/s^2, from --g.\n" % truth["gravity"]
    assert said in result.stdout
    assert result.stdout.index(said) < result.stdout.index("Pose 1 of 9")
    # The person was guided through every pose and told when each was captured.
    for pose in range(1, 10):
        assert "Pose %d of 9" % pose in result.stdout
        assert "Pose %d captured." % pose in result.stdout
    # The gyro's part of the summary (issue 24): the person here sets the
    # board down in each pose without turning it (the emulator's orient), so
    # the gyro reads no turn, and its scale is not fitted: said so.
    assert "Gyroscope (9 still poses, 8 moves between them used):" in result.stdout
    assert "scale and misalignment: not applied: the moves do not determine" in result.stdout
    # Not fitted at all: without rotation a fit would only wander (and keep
    # the bus waiting on a slow board).
    assert "the board was not turned between the poses" in result.stdout
    assert report["gyro"]["scale_applies"] is False

    shown = json.loads(wizard(bus, "show", "--json").stdout)
    assert shown["calibrated"] is True
    for i in range(3):
        assert shown["O"][i] == pytest.approx(report["O"][i], abs=1e-9)
        for j in range(3):
            assert shown["S"][i][j] == pytest.approx(report["S"][i][j], abs=1e-9)
    assert shown["g"] == pytest.approx(truth["gravity"])
    assert shown["id"] == out["calibration_id"]
    human = wizard(bus, "show")
    assert "Calibration in use for mpu6050" in human.stdout
    assert "%+.6f" % report["S"][0][0] in human.stdout

    # The exported capture fits offline to the same calibration.
    offline = subprocess.run([harness.WIZARD, "fit", capture, "--json"], capture_output=True,
                             text=True, timeout=60)
    assert offline.returncode == 0, offline.stdout + offline.stderr
    refit = json.loads(offline.stdout)
    for i in range(3):
        assert refit["O"][i] == pytest.approx(report["O"][i], abs=1e-6)


SNAKE_CASE = re.compile(r"^[a-z][a-z0-9_]*$")


def check_snake_case(value, path="$"):
    """Every key of a JSON document is snake_case; S and O are the model's names."""
    if isinstance(value, dict):
        for key, item in value.items():
            assert key in ("S", "O") or SNAKE_CASE.match(key), "%s.%s" % (path, key)
            check_snake_case(item, path + "." + key)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            check_snake_case(item, "%s[%d]" % (path, i))


def check_calibration_layout(c):
    assert len(c["S"]) == 3 and all(len(row) == 3 for row in c["S"]), c["S"]
    assert all(isinstance(v, float) for row in c["S"] for v in row)
    assert len(c["O"]) == 3 and all(isinstance(v, float) for v in c["O"])
    assert 9.7 < c["g"] < 9.9 and c["scale"] > 0


def test_one_json_schema_for_status_show_fit_and_check(setup):
    """Issue 14: status, show, fit and check --json speak one schema:
    snake_case keys and the calibration as S (3 rows), O, g and scale."""
    bus, daemon, truth, directory = setup
    capture = os.path.join(directory, "capture.json")
    status = json.loads(wizard(bus, "status", "--json").stdout)
    show = json.loads(wizard(bus, "show", "--json").stdout)
    offline = subprocess.run([harness.WIZARD, "fit", capture, "--json"], capture_output=True,
                             text=True, timeout=60)
    fit = json.loads(offline.stdout)
    checked = wizard(bus, "check", capture, "--json")
    check = json.loads(checked.stdout)
    for document in (status, show, fit, check):
        check_snake_case(document)
    for calibration in (status["calibration"], show, fit, check["calibration"]):
        check_calibration_layout(calibration)
    # status shows exactly what show shows; check names what it scored.
    assert status["calibration"] == show
    assert check["calibration"]["S"] == show["S"] and check["calibration"]["O"] == show["O"]
    assert check["calibration"]["source"] == "the calibration in use (accelcald)"
    assert sum(fit["S"], []) == pytest.approx(sum(show["S"], []), abs=1e-6)
    assert show["calibrated"] is True and len(show["id"]) == 32
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{6}Z", show["calibrated_at"])
    assert show["calibrated_at_us"] > 0
    assert set(status) == {"sensor", "calibration", "drift", "wizard"}
    assert set(status["drift"]) == {"rms_mg", "still_periods", "orientations", "since",
                                    "since_us", "bound_mg", "advice"}
    assert status["drift"]["bound_mg"] == pytest.approx(1.0)
    assert status["sensor"] == {"device": "mpu6050", "uri": status["sensor"]["uri"],
                                "state": "streaming",
                                "sample_rate_hz": status["sensor"]["sample_rate_hz"],
                                "scale": pytest.approx(truth["scale"]),
                                "readings_socket": daemon.socket_path}
    assert set(status["wizard"]) == {"state", "pose", "pose_count", "progress", "owner",
                                     "last_error"}
    assert status["wizard"]["state"] == "idle" and status["wizard"]["owner"] is None
    assert status["wizard"]["last_error"] == ""


def test_watch_streams_corrected_readings(setup):
    bus, daemon, truth, _ = setup
    harness.emuctl("orient", 0.3, -0.2, 0.93)
    time.sleep(0.5)
    result = wizard(bus, "watch", "--count", "25", "--json", timeout=60)
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert lines[0]["class"] == "HELLO" and lines[0]["calibrated"] is True
    accel = [line for line in lines if line["class"] == "ACCEL"]
    assert len(accel) == 25
    norms = [math.sqrt(a["x"] ** 2 + a["y"] ** 2 + a["z"] ** 2) for a in accel]
    # Calibrated: |a| is local g, in an orientation never used in the fit.
    # Single readings carry ~2 mg of noise per axis; their mean far less.
    assert sum(norms) / len(norms) == pytest.approx(truth["gravity"], abs=0.015)
    assert all(abs(n - truth["gravity"]) < 0.1 for n in norms)
    human = wizard(bus, "watch", "--count", "3", "--raw", timeout=60)
    assert human.returncode == 0
    assert "calibrated" in human.stdout.splitlines()[0]
    readings = [l for l in human.stdout.splitlines() if not l.startswith("#") and "|a|" in l]
    assert len(readings) == 3
    assert all("raw" in l for l in readings)
    assert "# 3 readings: mean |a|" in human.stdout.splitlines()[-1]
    harness.emuctl("orient", 1, 1, 1)


def test_a_pose_moved_during_capture_is_rejected_and_retried(setup):
    bus, daemon, truth, _ = setup
    result = play(bus, "--yes", "--seconds", "2", "--g", repr(truth["gravity"]), fidget=2)
    assert result.returncode == 0, result.stdout + result.stderr + daemon.read_log()
    assert "Pose 2 rejected:" in result.stdout
    # The daemon's reason inside the wizard's sentence: one full stop, not two.
    assert ".." not in result.stdout.replace("...", ""), result.stdout
    rejected_at = result.stdout.index("Pose 2 rejected:")
    assert "Pose 2 captured." in result.stdout[rejected_at:]
    assert "Saved" in result.stdout


def test_a_warming_sensor_is_announced_and_its_biased_poses_refused(setup):
    """The emulated die warms by 15 degC (tau 120 s) from the run's start:
    the run says it is still warming up while it captures, and the fit is
    refused by the warm-up rule (docs/calibration.md, "Temperature"),
    leaving the calibration in use as it was."""
    bus, daemon, truth, _ = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)
    harness.emuctl("temperature", "warmup", 15, 120)
    try:
        result = play(bus, "--yes", "--seconds", "4", "--g", repr(truth["gravity"]))
    finally:
        harness.emuctl("temperature", "warmup", 0)
        harness.emuctl("temperature", "set", truth["thermal"]["ambient_c"])
    seen = result.stdout + result.stderr
    assert re.search(r"Still warming up: the sensor is at [0-9.]+ degC and rising [0-9.]+ degC/min",
                     seen), seen + daemon.read_log()
    assert result.returncode == 1, seen
    assert "the die temperature changed by" in seen and "let the board warm up" in seen, seen
    after = json.loads(wizard(bus, "show", "--json").stdout)
    assert after.get("id") == before.get("id")


def test_twelve_poses_estimate_accuracy_and_a_discarded_result_changes_nothing(setup):
    bus, daemon, truth, _ = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)
    # Not --yes and not a terminal: the save question is answered on stdin.
    result = play(bus, "--poses", "12", "--seconds", "1", "--g", repr(truth["gravity"]),
                  answer="n\n")
    assert result.returncode == 7, result.stdout + result.stderr + daemon.read_log()
    assert "Pose 12 of 12" in result.stdout
    assert "Calibration from 12 poses" in result.stdout
    loo = [l for l in result.stdout.splitlines() if "leave-one-out over 12 poses" in l]
    assert len(loo) == 1 and "mg RMS" in loo[0] and "mg max" in loo[0]
    assert "expected at orientations it never saw" in result.stdout
    assert "cannot estimate" not in result.stdout
    assert "Against the calibration in use" in result.stdout
    assert "Save this calibration?" in result.stdout
    assert "Discarded: the calibration in use is unchanged." in result.stdout
    assert json.loads(wizard(bus, "show", "--json").stdout) == before
    assert json.loads(wizard(bus, "status", "--json").stdout)["wizard"]["state"] == "idle"


def test_run_json_to_a_file_is_only_json_and_the_question_goes_to_stderr(setup):
    bus, daemon, truth, directory = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)
    data = os.path.join(directory, "run.json")
    # As `calib-wizard run --json > run.json` with the answer piped in.
    result = play(bus, "--json", "--seconds", "1", "--g", repr(truth["gravity"]), stdout=data,
                  answer="n\n")
    assert result.returncode == 7, result.stdout + result.stderr + daemon.read_log()
    with open(data) as f:
        out = json.load(f)  # the whole file: one JSON document, nothing else
    assert out["status"] == "ok" and out["saved"] is False
    assert len(out["report"]["poses"]) == 9
    # The person saw the poses, the summary and the question, on stderr.
    assert "Pose 9 of 9" in result.stdout
    assert "Save this calibration? It is used at once. [y/N]" in result.stdout
    assert "Discarded" not in open(data).read()
    assert json.loads(wizard(bus, "show", "--json").stdout) == before


class Follower:
    """Reads a running calib-wizard's stream line by line, beside the test."""

    def __init__(self, stream):
        self.lines = []
        self.thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self.thread.start()

    def _read(self, stream):
        for line in stream:
            self.lines.append(line)

    def text(self):
        return "".join(self.lines)

    def wait_for(self, needle, timeout, after=0):
        return harness.wait_for(lambda: needle in "".join(self.lines[after:]), timeout,
                                repr(needle))


# The nine-pose design's directions (daemon/capture/pose_design.cpp), by pose.
R2 = 1 / math.sqrt(2)
NINE_POSES = {1: (0, 0, 1), 2: (0, 0, -1), 3: (1, 0, 0), 4: (-1, 0, 0), 5: (0, 1, 0),
              6: (0, -1, 0), 7: (R2, R2, 0), 8: (0, R2, R2), 9: (R2, 0, R2)}


def test_any_order_captures_whichever_pose_still_to_do_the_board_rests_in(setup):
    bus, daemon, truth, _ = setup
    person = Person(seed=3)
    child = subprocess.Popen([harness.WIZARD, "--bus", bus.address, "run", "--any-order",
                              "--yes", "--json", "--seconds", "1", "--g", repr(truth["gravity"])],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = Follower(child.stderr)
    try:
        seen.wait_for("Any order: still to do: 1 +Z up, 2 -Z up, 3 +X up, 4 -X up, 5 +Y up, "
                      "6 -Y up, 7 +X+Y tilt, 8 +Y+Z tilt, 9 +Z+X tilt\n", 30)
        order = [7, 3, 9, 1, 5, 2, 8, 4, 6]
        for i, pose in enumerate(order):
            mark = len(seen.lines)
            person.hold(NINE_POSES[pose], "pose %d" % pose)
            seen.wait_for("Pose %d captured." % pose, 30, mark)
            if i == 1:
                # Back to a pose already done: said, never taken as a new one.
                mark = len(seen.lines)
                person.hold(NINE_POSES[7], "pose 7 again")
                seen.wait_for("Pose 7 rejected: this is pose 7 (+X+Y tilt) again, already "
                              "captured; still to do: 1 (+Z up), 2 (-Z up), 4 (-X up), 5 (+Y up), "
                              "6 (-Y up), 8 (+Y+Z tilt), 9 (+Z+X tilt). Rest the board in a pose "
                              "still to do.", 30, mark)
                seen.wait_for("Any order: still to do: 1 +Z up, 2 -Z up, 4 -X up, 5 +Y up, "
                              "6 -Y up, 8 +Y+Z tilt, 9 +Z+X tilt\n", 5)
        out, _ = child.communicate(timeout=120)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    seen.thread.join(timeout=10)
    assert child.returncode == 0, seen.text() + daemon.read_log()
    captured = [int(m) for m in re.findall(r"Pose (\d) captured\.", seen.text())]
    assert captured == order
    result = json.loads(out)
    assert result["saved"] is True and len(result["report"]["poses"]) == 9
    check_close_to_truth(result["report"], truth)


def first_lines_of_a_run(bus, *args, answer=None):
    """What `run ARGS` says until its first pose; then it is interrupted."""
    child = subprocess.Popen([harness.WIZARD, "--bus", bus.address, "run", *args],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    if answer:
        child.stdin.write(answer)
        child.stdin.flush()
    seen = Follower(child.stdout)
    try:
        seen.wait_for("Pose 1 of 9", 30)
    finally:
        child.send_signal(signal.SIGINT)
        child.communicate(timeout=30)
    seen.thread.join(timeout=10)
    return seen.text()


def test_the_g_and_where_it_comes_from_is_said_before_the_first_pose(setup):
    bus, daemon, truth, _ = setup
    harness.emuctl("orient", 1, 1, 1)
    text = first_lines_of_a_run(bus, "--yes")
    assert "Gravity: %.5f m/s^2, from accelcald's configuration (gravity).\n" % \
        truth["gravity"] in text
    text = first_lines_of_a_run(bus, "--yes", "--latitude", "45", "--altitude", "100")
    assert re.search(r"Gravity: 9\.805[89]\d m/s\^2, from --latitude 45 --altitude 100 "
                     r"\(WGS-84 normal gravity\)\.\n", text), text
    with harness.daemon_without_gravity(daemon):
        status = json.loads(wizard(bus, "status", "--json").stdout)
        assert status["wizard"]["state"] == "idle"
        standard = ("Gravity: 9.80665 m/s^2, the standard value: none is set with --g, "
                    "--latitude or in accelcald.conf, and {}. Local g differs from it by up to "
                    "0.3 % (about 3 mg), which this calibration will carry; give --latitude or "
                    "--g for a better one.\n")
        assert standard.format("--yes asks nothing") in first_lines_of_a_run(bus, "--yes")
        # Not a terminal: nobody is asked, whatever stdin holds.
        text = first_lines_of_a_run(bus, answer="9.81\n")
        assert standard.format("there is no terminal to ask on") in text
        assert "Local gravity is not set" not in text
    harness.emuctl("orient", 1, 1, 1)


def test_run_no_discards_without_asking(setup):
    bus, daemon, truth, directory = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)
    data = os.path.join(directory, "run-no.json")
    result = play(bus, "--no", "--json", "--seconds", "1", "--g", repr(truth["gravity"]),
                  stdout=data)
    assert result.returncode == 7, result.stdout + result.stderr + daemon.read_log()
    with open(data) as f:
        assert json.load(f)["saved"] is False
    assert "Save this calibration?" not in result.stdout
    assert json.loads(wizard(bus, "show", "--json").stdout) == before
    assert wizard(bus, "run", "--yes", "--no").returncode == 2


def test_reset_returns_to_raw_readings(setup):
    bus, *_ = setup
    result = wizard(bus, "reset", "--yes")
    assert result.returncode == 0, result.stderr
    assert json.loads(wizard(bus, "show", "--json").stdout)["calibrated"] is False
    hello = json.loads(wizard(bus, "watch", "--count", "1", "--json").stdout.splitlines()[0])
    assert hello["calibrated"] is False


def test_a_second_run_while_one_is_in_progress_is_busy(setup):
    bus, *_ = setup
    with harness.waiting_run(bus) as first:
        second = wizard(bus, "run", "--yes", timeout=60)
        assert second.returncode == 6
        assert "another calibration is in progress" in second.stderr
        status = json.loads(wizard(bus, "status", "--json").stdout)
        assert status["wizard"]["owner"]["bus_name"].startswith(":")
        # A person and a process, from the bus's credentials, not ":1.16".
        human = wizard(bus, "status").stdout
        assert re.search(r"owned by root \(uid 0\), calib-wizard\[%d\]" % first.pid, human), human
    _, err = first.output
    assert first.returncode == 7, err
    assert "cancelled" in err
    harness.wait_for(lambda: json.loads(wizard(bus, "status", "--json").stdout)
                     ["wizard"]["state"] == "idle", 30, "the wizard to be idle")
    harness.emuctl("orient", 1, 1, 1)


def test_export_without_a_session_says_why(setup):
    bus, _, _, directory = setup
    result = wizard(bus, "export", os.path.join(directory, "never.json"))
    assert result.returncode != 0
    assert "Failed to call ExportCapture" in result.stderr
    assert not os.path.exists(os.path.join(directory, "never.json"))


def test_no_device_is_exit_5_with_what_to_do(setup):
    bus, *_ = setup
    harness.emuctl("unplug")
    try:
        harness.wait_for(lambda: json.loads(wizard(bus, "status", "--json").stdout)
                         ["sensor"]["state"] != "streaming", 30, "the daemon to see the unplug")
        status = wizard(bus, "status")
        assert status.returncode == 5
        assert "inv_mpu6050" in status.stderr
        run = wizard(bus, "run", "--yes", timeout=60)
        assert run.returncode == 5
        assert "not streaming" in run.stderr
    finally:
        harness.emuctl("plug")
    harness.wait_for(lambda: json.loads(wizard(bus, "status", "--json").stdout)
                     ["sensor"]["state"] == "streaming", 60, "the device to come back")


def test_changing_the_calibration_needs_authorization(setup):
    bus, *_ = setup
    # Not root, and no polkit on this bus to allow it.
    result = wizard(bus, "reset", "--yes", user=65534)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "not authorized" in result.stderr
    assert "io.accelcal.calibrate" in result.stderr
    # Reading stays open to everyone.
    assert wizard(bus, "status", user=65534).returncode == 0


def test_no_daemon_on_the_bus_is_exit_3(setup):
    directory = harness.tempdir()
    empty = harness.PrivateBus(directory)
    try:
        result = wizard(empty, "status")
        assert result.returncode == 3
        assert "accelcald is not running" in result.stderr
        assert wizard(empty, "show", "--json").returncode == 3
    finally:
        empty.stop()
        shutil.rmtree(directory, ignore_errors=True)
    result = subprocess.run([harness.WIZARD, "--bus", "unix:path=/nonexistent/bus", "status"],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 3
