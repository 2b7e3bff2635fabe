# SPDX-License-Identifier: LGPL-2.1-or-later
"""The interactive `calib-wizard run`, driven as a person would, in a real
terminal: tmux runs it in a pane, the test reads the pane (capture-pane) and
types keys (send-keys), and the simulated person turns the emulated board to
whatever the screen asks for.  Runs under tests/emulator/emulated-mpu6050
against accelcald on a private bus.
"""

import json
import math
import os
import re
import shlex
import subprocess
import sys
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from harness import wizard  # noqa: E402
from person import REJECTED_RE, Person, parse_request  # noqa: E402

SCREEN_TIMEOUT = 120  # seconds any one expected screen may take to appear


class Pane:
    """calib-wizard in a tmux pane of its own server."""

    def __init__(self, command, name, width=110, height=58, term="xterm", raw=None):
        self.server = ["tmux", "-L", "accelcal-%d-%s" % (os.getpid(), name), "-f", "/dev/null"]
        # With raw, what the program writes is also kept byte for byte (escapes
        # included): the command waits a moment so that none of it is missed.
        shell = "%s%s; echo EXIT=$?; sleep 3600" % ("sleep 1; " if raw else "", command)
        subprocess.run(self.server + ["new-session", "-d", "-s", name, "-x", str(width), "-y",
                                      str(height), "env", "TERM=" + term, "sh", "-c", shell],
                       check=True, env=dict(os.environ, TERM="xterm"))
        if raw:
            subprocess.run(self.server + ["pipe-pane", "-t", name, "cat >> " + shlex.quote(raw)],
                           check=True)
        self.name = name

    def screen(self, history=False, joined=False):
        # joined (-J): a line the terminal wrapped comes back as one line.
        args = ["capture-pane", "-p", "-t", self.name] + (["-S", "-300"] if history else []) + \
            (["-J"] if joined else [])
        return subprocess.run(self.server + args, capture_output=True, text=True,
                              check=True).stdout

    def keys(self, *keys):
        subprocess.run(self.server + ["send-keys", "-t", self.name, *keys], check=True)

    def wait_for(self, predicate, what, timeout=SCREEN_TIMEOUT, joined=False):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            text = self.screen(joined=joined)
            if predicate(text):
                return text
            time.sleep(0.2)
        raise AssertionError("screen never showed %s; it shows:\n%s" % (what, self.screen(True)))

    def exit_code(self):
        m = re.search(r"EXIT=(\d+)", self.screen(True))
        return int(m.group(1)) if m else None

    def wait_for_exit(self):
        """calib-wizard's exit status, once it ended."""
        self.wait_for(lambda t: "EXIT=" in t, "the end of the run")
        return self.exit_code()

    def quit(self):
        """q, then calib-wizard's exit status once it ended."""
        self.keys("q")
        return self.wait_for_exit()

    def close(self):
        subprocess.run(self.server + ["kill-server"], capture_output=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


@pytest.fixture(scope="module")
def setup():
    harness.ensure_ptys()
    # The board at (1, 1, 1), in no pose of the design: nothing is captured
    # before the person acts.
    with harness.daemon_on_private_bus() as (bus, daemon, truth, _):
        yield bus, daemon, truth


def run_command(bus, truth, *extra, seconds=2):
    return " ".join(shlex.quote(a) for a in [harness.WIZARD, "--bus", bus.address, "run",
                                              "--seconds", str(seconds),
                                              "--g", repr(truth["gravity"]), *extra])


def test_a_person_calibrates_by_following_the_screen(setup):
    bus, daemon, truth = setup
    person = Person(seed=11)
    wrong_pose = 3
    seen = {"drawing": False, "hold still": False, "tilt": False}
    reason = None
    declined = False
    with Pane(run_command(bus, truth), "run") as pane:
        current = None
        while pane.exit_code() is None:
            text = pane.screen()
            if "Save this calibration?" in text:
                break
            if "capture three more" in pane.screen(joined=True) and not declined:
                declined = True
                pane.keys("n")  # nine are enough this time: the summary says what that costs
                continue
            request = parse_request(text)
            seen["drawing"] |= "table" in text and "up" in text
            seen["hold still"] |= "HOLD STILL" in text and "%" in text
            seen["tilt"] |= "Tilt error" in text
            if not request or request[0] == current:
                time.sleep(0.2)
                continue
            current, count, label, direction = request
            assert count == 9
            if current != wrong_pose:
                person.hold(direction, label)
                continue
            # This time the person gets it wrong, waits for the board to
            # settle, and asks for the capture with Enter.
            person.hold_wrong(direction, label)
            pane.wait_for(lambda t: re.search(r"Tilt error\s+([0-9.]+)", t) and
                          float(re.search(r"Tilt error\s+([0-9.]+)", t).group(1)) > 45 and
                          " still" in t, "a large tilt error on a still board")
            pane.keys("Enter")
            text = pane.wait_for(lambda t: REJECTED_RE.search(t), "the rejection")
            m = REJECTED_RE.search(text)
            assert int(m.group(1)) == wrong_pose
            reason = m.group(2)
            # The same pose is asked for again: now held right.
            assert parse_request(text)[0] == wrong_pose
            person.hold(direction, label)

        text = pane.wait_for(lambda t: "Save this calibration?" in t, "the save question")
        full = pane.screen(history=True)
        assert "Calibration from 9 poses" in full
        assert "S = [" in full and "O = [" in full
        assert "cannot estimate their own" in full
        assert "Design conditioning" in full
        assert "Six-position method" in full
        assert "Against" in full and "readings change by" in full
        pane.keys("y")
        assert pane.wait_for_exit() == 0, pane.screen(True) + daemon.read_log()
        assert "Saved" in pane.screen(True)

    assert reason and len(reason) > 5, reason
    assert declined
    assert all(seen.values()), seen
    shown = json.loads(wizard(bus, "show", "--json").stdout)
    assert shown["calibrated"] is True
    for i in range(3):
        assert shown["O"][i] == pytest.approx(truth["O_true"][i], abs=0.02)
        for j in range(3):
            assert shown["S"][i][j] == pytest.approx(truth["S_true"][i][j], abs=3e-3)
    human = wizard(bus, "show").stdout
    assert "%+.6f" % shown["S"][1][1] in human


def test_r_starts_over_and_q_quits_leaving_the_calibration(setup):
    bus, daemon, truth = setup
    before = json.loads(wizard(bus, "show", "--json").stdout)
    person = Person(seed=12)
    with Pane(run_command(bus, truth), "quit") as pane:
        text = pane.wait_for(lambda t: parse_request(t), "the first pose")
        _, _, label, direction = parse_request(text)
        person.hold(direction, label)
        pane.wait_for(lambda t: "Pose 1 captured." in t, "pose 1 captured")
        assert "1 of 9 poses captured" in pane.screen()
        harness.emuctl("orient", 1, 1, 1)  # picked up: no longer any pose
        pane.keys("r")
        text = pane.wait_for(lambda t: "Starting over" in t and "0 of 9 poses captured" in t,
                             "the restart")
        assert parse_request(text)[0] == 1
        assert pane.quit() == 7
        assert "calibration in use is" in pane.screen(True)
    status = json.loads(wizard(bus, "status", "--json").stdout)
    assert status["wizard"]["state"] == "idle"
    after = json.loads(wizard(bus, "show", "--json").stdout)
    assert after == before


def follow_poses(pane, person, poses, check):
    """Holds the board as asked for the first `poses` poses, calling check(text, pose) on
    each new pose's screen, then quits with q (or, after the last, answers no to the
    three more poses and to the save)."""
    capture_poses(pane, person, poses, check, [])
    if poses == 9:  # all done: the offer of three more, and the save question, answered no
        # A question is written as it is: the terminal wraps it anywhere.
        pane.wait_for(lambda t: "capture three more" in t, "the offer of three more poses",
                      joined=True)
        pane.keys("n")
        pane.wait_for(lambda t: "Save this calibration?" in t, "the save question")
        pane.keys("n")
    else:
        pane.keys("q")
    assert pane.wait_for_exit() == 7, pane.screen(True)


def capture_poses(pane, person, poses, check, done):
    """Holds the board as the screen asks until `poses` poses are done (`done`: those
    already captured, extended in place)."""
    while len(done) < poses:
        # From the scrollback too: plain lines (TERM=dumb) scroll.
        deadline = time.monotonic() + SCREEN_TIMEOUT
        while True:
            request = parse_request(pane.screen(history=True))
            if request and request[0] not in done:
                break
            assert time.monotonic() < deadline, "no pose %d: %s" % (len(done) + 1,
                                                                    pane.screen(True))
            time.sleep(0.2)
        pose, _, label, direction = request
        check(pane.screen(joined=True), pose)
        done.append(pose)
        person.hold(direction, label)
        deadline = time.monotonic() + SCREEN_TIMEOUT
        while "Pose %d captured." % pose not in pane.screen(history=True):
            assert time.monotonic() < deadline, "pose %d never captured: %s" % (
                pose, pane.screen(True))
            time.sleep(0.2)


@pytest.mark.parametrize("width,height", [(80, 24), (60, 20)])
def test_every_pose_fits_the_terminal_and_redraws_in_place(setup, width, height):
    bus, daemon, truth = setup
    person = Person(seed=20 + width)
    harness.emuctl("orient", 1, 1, 1)

    def check(text, pose):
        lines = text.splitlines()
        # Nothing longer than the terminal: no line was wrapped (cut) by it.
        for line in lines:
            assert len(line.rstrip()) <= width, "cut at %d columns: %r" % (width, line)
        assert len(lines) <= height
        assert any(line.startswith("Pose %d of 9: " % pose) for line in lines), text
        assert "q = quit" in text, text

    with Pane(run_command(bus, truth), "fit%d" % width, width, height) as pane:
        follow_poses(pane, person, 9, check)
        # Redrawn in place: the screen's title was never pushed into the scrollback.
        history = pane.screen(history=True)
        assert history.count("calib-wizard  --") == 1, history


def test_a_dumb_terminal_gets_plain_wrapped_lines_and_no_escapes(setup, tmp_path):
    bus, daemon, truth = setup
    person = Person(seed=30)
    harness.emuctl("orient", 1, 1, 1)
    raw = str(tmp_path / "raw")

    def check(text, pose):
        for line in text.splitlines():
            assert len(line.rstrip()) <= 60, "cut at 60 columns: %r" % line
        # The title is on the screen, not scrolled away by the drawing.
        assert "Pose %d of 9" % pose in text, text

    with Pane(run_command(bus, truth), "dumb", 60, 20, term="dumb", raw=raw) as pane:
        follow_poses(pane, person, 3, check)
    output = open(raw, "rb").read()
    assert b"Pose 3 of 9" in output
    assert b"\x1b" not in output, output[:400]


def test_colour_on_a_colour_terminal_and_never_with_no_color(setup, tmp_path):
    bus, daemon, truth = setup
    harness.emuctl("orient", 1, 1, 1)
    for no_color, coloured in ((None, True), ("1", False)):
        raw = str(tmp_path / ("raw-%s" % no_color))
        command = run_command(bus, truth)
        if no_color:
            command = "NO_COLOR=1 " + command
        with Pane(command, "colour%s" % no_color, 80, 24, raw=raw) as pane:
            pane.wait_for(lambda t: parse_request(t), "the first pose")
            pane.quit()
        output = open(raw, "rb").read()
        assert b"\x1b[H" in output  # a terminal that can: the screen is redrawn
        assert (b"\x1b[1mPose 1 of 9" in output) == coloured, output[:400]


def live_line(text):
    m = re.search(r"Tilt error\s+([0-9.]+) degrees, ([^|]*?)\s+\|a\|", text)
    return (float(m.group(1)), m.group(2)) if m else None


def test_a_board_moved_during_the_capture_is_captured_once_it_rests(setup):
    """The issue's stall, as a person meets it: the board starts tilted 14 degrees
    (accepted: the capture starts), is moved into the exact pose 2 s into the
    capture, and held still.  The move is rejected and the rest is captured; the
    hint never asks for a correction inside the tolerance."""
    bus, daemon, truth = setup
    harness.emuctl("orient", 1, 1, 1)
    with Pane(run_command(bus, truth, seconds=4), "stall", 80, 24) as pane:
        text = pane.wait_for(lambda t: parse_request(t), "the first pose")
        pose, _, _, direction = parse_request(text)
        assert pose == 1 and direction == (0.0, 0.0, 1.0), text
        tilt = math.radians(14)
        harness.emuctl("orient", math.sin(tilt), 0, math.cos(tilt))
        text = pane.wait_for(lambda t: "HOLD STILL" in t, "the capture starting at 14 degrees")
        error, hint = live_line(text)
        # The error shown is that of one uncalibrated reading: the emulated
        # sensor's offset and scale errors add about 2 degrees to the 14, its
        # noise a few tenths (16.0 was seen).  Well inside the 25 degree
        # tolerance either way, which is what the hint must respect.
        assert 11 < error < 19 and hint == "good, hold still", text
        time.sleep(2)
        # One step into the exact pose: a move far shorter than a detector window.
        harness.emuctl("orient", 0, 0, 1)
        rejected = time.monotonic()
        text = pane.wait_for(lambda t: "Pose 1 rejected: the board moved" in t, "the rejection",
                             timeout=10)
        text = pane.wait_for(lambda t: "Pose 1 captured." in t,
                             "pose 1 captured after the rest", timeout=15)
        took = time.monotonic() - rejected
        print("[stall] captured %.1f s after the move (capture time 4 s)" % took)
        assert took < 4 + 3, took
        pane.quit()


def test_the_hint_respects_the_tolerance(setup):
    bus, daemon, truth = setup
    harness.emuctl("orient", 1, 1, 1)
    with Pane(run_command(bus, truth), "hint", 80, 24) as pane:
        pane.wait_for(lambda t: parse_request(t), "the first pose")
        # Far off: a direction to move; inside the tolerance: nothing to correct.
        harness.emuctl("orient", math.sin(math.radians(40)), 0, math.cos(math.radians(40)))
        # (The emulated sensor's own errors add a few degrees.)
        text = pane.wait_for(lambda t: live_line(t) and 34 < live_line(t)[0] < 50,
                             "a 40 degree tilt")
        assert live_line(text)[1].startswith("raise the "), text
        pane.quit()


def test_with_no_g_anywhere_a_person_is_asked_once_before_the_first_pose(setup):
    bus, daemon, truth = setup
    harness.emuctl("orient", 1, 1, 1)
    command = " ".join(shlex.quote(a) for a in [harness.WIZARD, "--bus", bus.address, "run",
                                                 "--seconds", "2"])
    with harness.daemon_without_gravity(daemon):
        with Pane(command, "gravity", 80, 24) as pane:
            pane.wait_for(lambda t: "Local gravity is not set" in t, "the gravity question")
            assert "Pose 1 of 9" not in pane.screen(True)  # asked before the first pose
            pane.keys("abc", "Enter")
            pane.wait_for(lambda t: "Not used: 'abc' is not understood" in t.replace("\n", " "),
                          "the answer refused")
            pane.keys("45 100", "Enter")
            pane.wait_for(lambda t: parse_request(t), "the first pose")
            said = " ".join(pane.screen().split())  # wrapped at the width
            assert re.search(r"Gravity: 9\.805[89]\d m/s\^2, from latitude 45, altitude 100 m as "
                             r"entered \(WGS-84 normal gravity\)\.", said), said
            pane.keys("r")  # starting over does not ask again
            pane.wait_for(lambda t: "Starting over" in t, "the restart")
            assert "Local gravity is not set" not in pane.screen(True)
            assert pane.quit() == 7


def test_after_nine_poses_three_more_give_an_honest_accuracy_estimate(setup):
    bus, daemon, truth = setup
    harness.emuctl("orient", 1, 1, 1)
    person = Person(seed=31)
    with Pane(run_command(bus, truth, seconds=1), "twelve", 80, 24) as pane:
        done = []
        capture_poses(pane, person, 9, lambda text, pose: None, done)
        text = pane.wait_for(lambda t: "capture three more" in t, "the offer of three more",
                             joined=True)
        assert "All nine poses captured. Nine poses fit the calibration exactly and cannot " \
            "say how accurate it is: capture three more (about a minute) for an honest " \
            "accuracy estimate? [Y/n]" in text
        pane.keys("Enter")  # the default: yes
        pane.wait_for(lambda t: "Pose 10 of 12" in t, "pose 10 of 12")
        assert "Three more poses, 10 to 12, for the accuracy estimate." in \
            " ".join(pane.screen().split())
        capture_poses(pane, person, 12, lambda text, pose: None, done)
        assert sorted(done) == list(range(1, 13))
        pane.wait_for(lambda t: "Save this calibration?" in t, "the save question")
        summary = pane.screen(history=True, joined=True)
        assert "leave-one-out over 12 poses" in summary, summary
        assert "expected at orientations it never saw" in summary
        assert "not estimated" not in summary
        pane.keys("n")
        assert pane.wait_for_exit() == 7
