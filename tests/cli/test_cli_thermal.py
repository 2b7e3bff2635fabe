# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard thermal against accelcald on the emulated MPU6050 (issue 16).

Runs under tests/emulator/emulated-mpu6050 with a zero-g drift of 0.5, 0.5,
0.9 mg/degC, no sensitivity drift and a gyro bias that moves by 0.05, -0.04,
0.08 deg/s per degC (meson.build).  The board is calibrated
at 25 degC, then powered on cold again (`temperature warmup`): the die warms
by 15 degC within a minute and a half.  `thermal` records it at rest, is stopped
midway, resumes from its file, fits O(T) and stores it; the corrected
readings at a temperature 9 degC above the calibration's are then back
within 1 mg of g.  The same recording (accelcal-thermal/2) fits the gyro's
bias b(T), stored through SetGyroThermalDrift: the served gyro at rest at
+9 degC is back at zero where the chip's own output has drifted.  Recordings that are cut short, garbage, huge, links or
FIFOs are refused with a clear message and leave the calibration as it was;
an unprivileged user cannot apply one.
"""

import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402
from harness import wizard  # noqa: E402

DRIFT_MG = (0.5, 0.5, 0.9)  # what meson.build gives the emulator
GYRO_COEF_DEG_S = (0.05, -0.04, 0.08)  # its gyro's bias, deg/s per degC (meson.build)
GYRO_SCALE = 0.001064724  # in_anglvel_scale, rad/s per count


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


def stored_section(daemon, name):
    """A section of the store: key -> list of numbers."""
    section, values = None, {}
    with open(daemon.calibration, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = line
            elif section == name and "=" in line:
                key, value = (p.strip() for p in line.split("=", 1))
                values[key] = [float(v) for v in value.split()]
    return values


def served_gyro_at_rest(daemon, count=150):
    """The mean of what a readings client gets at rest, rad/s: the served
    gyro (gx, gy, gz) and the chip's own (graw_x, ...)."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(10)
    s.connect(daemon.socket_path)
    f = s.makefile("rwb")
    try:
        f.write(b'{"cmd":"watch","gyro_raw":true}\n')
        f.flush()
        rows = []
        while len(rows) < count + 10:
            line = json.loads(f.readline())
            if line.get("class") == "ACCEL" and line.get("graw_x") is not None:
                rows.append(line)
    finally:
        f.close()
        s.close()
    rows = rows[10:]
    mean = lambda keys: [sum(r[k] for r in rows) / len(rows) for k in keys]
    return mean(("gx", "gy", "gz")), mean(("graw_x", "graw_y", "graw_z"))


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
    # The emulated MPU6050 has a gyro: the gyro's uncorrected means too.
    assert json.loads(kept[0])["format"] == "accelcal-thermal/2"
    assert all(len(json.loads(line)["g"]) == 3 for line in kept[1:]), kept[:3]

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

    stored = stored_section(daemon, "[thermal]")
    assert stored["reference"][0] == pytest.approx(report["drift"]["reference_c"], abs=1e-9)
    assert stored["c1"] == pytest.approx([a["c1"] for a in axes], rel=1e-12)
    assert stored["range"] == pytest.approx([report["drift"]["min_c"],
                                             report["drift"]["max_c"]], abs=1e-9)
    recorded_s = time.monotonic() - started

    # The gyro's b(T), fitted from the same rests and stored after O(T).
    gyro = report["gyro"]
    assert gyro["status"] == "ok" and gyro["applied"] is True, gyro
    gyro_axes = gyro["drift"]["axes"]
    slopes = [a["c1_deg_s_per_c"] for a in gyro_axes]
    print("gyro b(T): %s deg/s per degC (emulated %s), %s; held out %.4f -> %.4f deg/s"
          % (["%.4f" % v for v in slopes], GYRO_COEF_DEG_S,
             [a["degree"] for a in gyro_axes], gyro["held_out_before_deg_s"],
             gyro["held_out_after_deg_s"]))
    # Within 0.005 deg/s per degC of the emulator's: a tenth of its smallest
    # slope, 0.05 deg/s (0.8 count) over the 10 degC recorded.  1 s
    # intervals of 50 readings average the gyro's noise (about one count)
    # to some 0.15 count each; the 23 or so intervals over 10 degC fix the
    # slope to about 0.0007 deg/s per degC (measured: within 0.0002).  The
    # bound has seven times that, for a loaded machine's fewer readings per
    # interval and a quadratic term the held-out choice may keep (its slope
    # at the reference is what is read).
    for axis, want in zip(gyro_axes, GYRO_COEF_DEG_S):
        assert axis["c1_deg_s_per_c"] == pytest.approx(want, abs=0.005), gyro_axes
        assert abs(axis["c2_deg_s_per_c2"]) < 0.001, gyro_axes
    assert gyro["held_out_after_deg_s"] < 0.3 * gyro["held_out_before_deg_s"], gyro
    stored_gyro = stored_section(daemon, "[gyro-thermal]")
    assert stored_gyro["c1"] == pytest.approx([a["c1"] for a in gyro_axes], rel=1e-12)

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

    # The gyro at rest at +9 degC: the chip's own output has drifted from
    # the calibration's bias (measured at 25 degC) by the emulated
    # 0.45/-0.36/0.72 deg/s (7/-6/12 counts); what accelcald serves, with
    # b(T) applied, is back at zero within 0.5 count on every axis.
    harness.emuctl("orient", 0, 0, 1)
    time.sleep(1.0)
    served, raw = served_gyro_at_rest(daemon)
    bias = stored_section(daemon, "[gyro]")["bias"]
    uncompensated = [r - b for r, b in zip(raw, bias)]
    print("gyro at rest at +9 degC: served %s counts, uncompensated %s counts"
          % (["%.2f" % (v / GYRO_SCALE) for v in served],
             ["%.2f" % (v / GYRO_SCALE) for v in uncompensated]))
    for axis in range(3):
        assert abs(served[axis]) < 0.5 * GYRO_SCALE, served
        want = math.radians(GYRO_COEF_DEG_S[axis]) * 9
        assert uncompensated[axis] == pytest.approx(want, abs=1.0 * GYRO_SCALE), uncompensated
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
