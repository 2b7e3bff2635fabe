# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard thermal against accelcald on the emulated MPU6050 (issue 16).

Runs under tests/emulator/emulated-mpu6050 with a zero-g drift of 0.5, 0.5,
0.9 mg/degC and no sensitivity drift (meson.build).  The board is calibrated
at 25 degC, then powered on cold again (`temperature warmup`): the die warms
by 15 degC within a minute and a half.  `thermal` records it at rest, is stopped
midway, resumes from its file, fits O(T) and stores it; the corrected
readings at a temperature 9 degC above the calibration's are then back
within 1 mg of g.  Recordings that are cut short, garbage, huge, links or
FIFOs are refused with a clear message and leave the calibration as it was;
an unprivileged user cannot apply one.
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from harness import wizard  # noqa: E402

DRIFT_MG = (0.5, 0.5, 0.9)  # what meson.build gives the emulator


@pytest.fixture(scope="module")
def setup():
    with harness.daemon_on_private_bus() as (bus, daemon, truth, directory):
        harness.emuctl("temperature", "set", 25)
        harness.calibrate(bus, truth, daemon=daemon)
        yield bus, daemon, truth, directory


def recording_span(path):
    """The span of temperatures in a recording so far, degC."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()[1:]
    except FileNotFoundError:
        return 0.0
    temps = [json.loads(line)["temp_c"] for line in lines if line.endswith("}")]
    return max(temps) - min(temps) if temps else 0.0


def stored_thermal(daemon):
    """The [thermal] section of the store: key -> list of numbers."""
    section, values = None, {}
    with open(daemon.calibration, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = line
            elif section == "[thermal]" and "=" in line:
                key, value = (p.strip() for p in line.split("=", 1))
                values[key] = [float(v) for v in value.split()]
    return values


def live_errors_mg(bus, directions):
    """| |A| - g | in mg at each direction, by calib-wizard check (live)."""
    check = subprocess.Popen([harness.WIZARD, "--bus", bus.address, "check", "--json",
                              "--seconds", "1", "--count", str(len(directions))],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for direction in directions:
        harness.emuctl("orient", *direction)
        time.sleep(1.8)
    out, err = check.communicate(timeout=30)
    assert check.returncode == 0, out + err
    return [abs(o["error_mg"]) for o in json.loads(out)["orientations"]]


def test_thermal_records_resumes_fits_and_corrects(setup):
    bus, daemon, truth, directory = setup
    recording = os.path.join(directory, "thermal.ndjson")
    harness.emuctl("orient", 0.3, -0.2, 0.93)
    harness.emuctl("still")
    started = time.monotonic()
    # Powered on cold again: the die warms from 25 by 15 degC, tau 30 s
    # (10 degC after 33 s: 1 s intervals fill the 15 bins the fit needs).
    harness.emuctl("temperature", "warmup", 15, 30)
    args = ["thermal", "--recording", recording, "--interval", "1"]
    first = subprocess.Popen([harness.WIZARD, "--bus", bus.address, *args],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    harness.wait_for(lambda: recording_span(recording) >= 3, 30, "3 degC recorded")
    # A bump: the interval in progress is thrown away, the recording goes on.
    harness.emuctl("shake", 2.0)
    time.sleep(0.8)
    harness.emuctl("still")
    harness.wait_for(lambda: recording_span(recording) >= 4.5, 30, "4.5 degC recorded")
    first.send_signal(signal.SIGINT)
    out, err = first.communicate(timeout=10)
    assert first.returncode == 7, out + err
    assert "Motion: the interval in progress is discarded" in out, out
    assert "Stopped at a span of" in err and "--resume" in err, err
    kept = open(recording, encoding="utf-8").read().splitlines()
    assert json.loads(kept[0])["format"] == "accelcal-thermal/1"

    # A reboot's worth of gap is a second here; --resume appends to the file.
    time.sleep(1.0)
    resumed = wizard(bus, *args, "--resume", "--json", timeout=90)
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr + daemon.read_log()
    assert "Resuming %s: %d intervals" % (recording, len(kept) - 1) in resumed.stderr
    report = json.loads(resumed.stdout)
    assert report["applied"] is True and report["span_c"] >= 10
    assert os.path.exists(recording + ".applied") and not os.path.exists(recording)
    lines = open(recording + ".applied", encoding="utf-8").read().splitlines()
    assert lines[:len(kept)] == kept and report["intervals"] == len(lines) - 1
    axes = report["drift"]["axes"]
    # The drift the fit found (linear or, where the held-out error chose it,
    # quadratic) against the emulator's, across the recording: within
    # 0.75 mg.  The emulator's drift is linear; a curvature chosen on the
    # noise of a loaded run (fewer samples an interval) bends the middle of
    # the span by up to 0.6 mg (4.13 against 4.70 mg at 5.2 degC on z in one
    # CI run) while the ends stay within 0.4 mg.  What the user gets, the
    # corrected readings at +9 degC, is held to 1 mg below.
    drift = report["drift"]
    top = drift["max_c"] - drift["reference_c"]
    for dt in (0.5 * top, top):
        for axis, want in zip(axes, DRIFT_MG):
            got = axis["c1_mg_per_c"] * dt + axis["c2_mg_per_c2"] * dt * dt
            assert got == pytest.approx(want * dt, abs=0.75), (dt, axes)
    # What it removes on the bins each fold did not fit: the uncompensated
    # RMS is the drift's spread over the span (9 mg end to end on z), what
    # is left is noise.
    assert report["held_out_before_mg"] > 2, report
    assert report["held_out_after_mg"] <= 1.0, report

    stored = stored_thermal(daemon)
    assert stored["reference"][0] == pytest.approx(report["drift"]["reference_c"], abs=1e-9)
    assert stored["c1"] == pytest.approx([a["c1"] for a in axes], rel=1e-12)
    assert stored["range"] == pytest.approx([report["drift"]["min_c"],
                                             report["drift"]["max_c"]], abs=1e-9)
    recorded_s = time.monotonic() - started

    # Later, 9 degC above the calibration: the corrected |A| is within 1 mg
    # of g where uncompensated it is off by up to 8 mg.
    harness.emuctl("temperature", "warmup", 0)
    harness.emuctl("temperature", "set", 34)
    time.sleep(0.5)
    directions = [(0, 0, 1), (0.8, 0.6, 0), (-0.577, 0.577, 0.577)]
    errors = live_errors_mg(bus, directions)
    print("thermal: %d intervals over %.1f degC in %.0f s; held out %.2f -> %.2f mg; "
          "at +9 degC |a| - g %s mg" % (report["intervals"], report["span_c"], recorded_s,
                                        report["held_out_before_mg"],
                                        report["held_out_after_mg"],
                                        ", ".join("%.2f" % e for e in errors)))
    assert max(errors) <= 1.0, errors
    harness.emuctl("temperature", "set", 25)


def write(path, data, mode=0o644):
    with open(path, "wb") as f:
        f.write(data)
    os.chmod(path, mode)


def refused(bus, path, code, *messages, user=None):
    result = wizard(bus, "thermal", "--recording", path, "--finish", timeout=30, user=user)
    assert result.returncode == code, result.stdout + result.stderr
    for message in messages:
        assert message in result.stdout + result.stderr, result.stdout + result.stderr
    return result


def test_hostile_recordings_are_refused_and_the_calibration_stays(setup):
    bus, daemon, _, directory = setup
    good = os.path.join(directory, "thermal.ndjson.applied")
    assert os.path.exists(good), "needs the recording of the test before"
    text = open(good, "rb").read()
    before = open(daemon.calibration, "rb").read()
    attack = os.path.join(directory, "attack.ndjson")

    write(attack, b"")
    refused(bus, attack, 8, "empty: not a thermal recording")
    write(attack, text[:30])  # cut in its header
    refused(bus, attack, 8, "cut short in its first line")
    write(attack, b"\x1b]0;owned\x07 garbage\n" + text)
    result = refused(bus, attack, 8, "line 1: not a JSON object")
    assert "\x1b" not in result.stderr
    lines = text.split(b"\n")
    lines[5] = lines[5].replace(b'"temp_c":', b'"temp_c":1e9,"x":')
    write(attack, b"\n".join(lines))
    refused(bus, attack, 8, "line 6: \"temp_c\" is not a die temperature")
    write(attack, text[:1] + b" " * (9 << 20) + text[1:])
    refused(bus, attack, 8, "larger than 8 MiB")
    # Cut in the middle of a line, after a few degC: the partial line is
    # dropped (and said), and the span is too small to fit.
    cut = text.index(b"\n", len(text) // 4) + 20
    write(attack, text[:cut])
    refused(bus, attack, 1, "last line of %s was incomplete" % attack,
            "thermal compensation needs at least 10 degC", "the recording is kept")
    os.unlink(attack)
    os.symlink(good, attack)
    refused(bus, attack, 8, "a symbolic link (not followed)")
    os.unlink(attack)
    os.mkfifo(attack)
    refused(bus, attack, 8, "not a regular file")
    os.unlink(attack)
    refused(bus, attack, 1, "No such file")
    assert open(daemon.calibration, "rb").read() == before

    # A good recording: only root (or whom polkit allows) may apply it;
    # --dry-run fits and reports for anyone, and stores nothing.
    write(attack, text)
    refused(bus, attack, 4, "not authorized", user=65534)
    dry = wizard(bus, "thermal", "--recording", attack, "--finish", "--dry-run", "--json",
                 user=65534, timeout=30)
    assert dry.returncode == 0, dry.stdout + dry.stderr
    assert json.loads(dry.stdout)["applied"] is False and os.path.exists(attack)
    assert open(daemon.calibration, "rb").read() == before
