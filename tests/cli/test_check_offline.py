# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard check FILE: a calibration scored on data it was not fitted on.

$CALIB_WIZARD is the binary under test; --calibration keeps the daemon out.
"""

import json
import os
import shlex
import subprocess
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import simulated_capture as sim  # noqa: E402

WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]
MG = 9.80665e-3


def wizard(*args):
    return subprocess.run([*WIZARD, *args], capture_output=True, text=True, timeout=60)


def fitted(tmp_path):
    """A calibration fitted on one capture, as fit --json writes it."""
    path = tmp_path / "fit.json"
    result = wizard("fit", sim.write(str(tmp_path / "eighteen.json"), count=18), "--json")
    assert result.returncode == 0, result.stdout
    path.write_text(result.stdout)
    return str(path)


def test_a_held_out_capture_is_scored_per_orientation(tmp_path):
    calibration = fitted(tmp_path)
    held_out = sim.write(str(tmp_path / "other.json"), count=18, seed=29)
    result = wizard("check", held_out, "--calibration", calibration, "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["count"] == 18 and len(report["orientations"]) == 18
    assert report["passed"] and report["status"] == "ok"
    assert 0 < report["rms_mg"] <= report["worst_mg"] < 1.0
    assert max(abs(o["error_mg"]) for o in report["orientations"]) == report["worst_mg"]
    human = wizard("check", held_out, "--calibration", calibration)
    assert human.returncode == 0
    assert "18 orientations:" in human.stdout and "mg RMS, worst" in human.stdout


def test_max_mg_makes_it_exit_1_above_the_bound(tmp_path):
    calibration = fitted(tmp_path)
    held_out = sim.write(str(tmp_path / "other.json"), count=18, seed=30)
    assert wizard("check", held_out, "--calibration", calibration, "--max-mg", "5").returncode == 0
    failed = wizard("check", held_out, "--calibration", calibration, "--max-mg", "0.001")
    assert failed.returncode == 1
    assert "FAIL: worst" in failed.stdout
    as_json = wizard("check", held_out, "--calibration", calibration, "--max-mg", "0.001",
                     "--json")
    assert as_json.returncode == 1
    assert json.loads(as_json.stdout)["passed"] is False


def test_a_wrong_calibration_shows_as_error(tmp_path):
    # Raw readings (S = I, O = 0) against the simulated sensor's offsets.
    raw = tmp_path / "identity.json"
    raw.write_text(json.dumps({"S": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "O": [0, 0, 0],
                               "g": sim.GRAVITY, "scale": sim.SCALE}))
    result = wizard("check", sim.write(str(tmp_path / "c.json"), count=18), "--calibration",
                    str(raw), "--json")
    assert result.returncode == 0
    assert json.loads(result.stdout)["worst_mg"] > 20


def test_show_json_is_a_calibration_too(tmp_path):
    # What `calib-wizard show --json` prints for the calibration in use.
    fit = json.loads(open(fitted(tmp_path)).read())
    shown = tmp_path / "show.json"
    shown.write_text(json.dumps({"calibrated": True, "device": "mpu6050", "S": fit["S"],
                                 "O": fit["O"], "g": fit["g"], "scale": fit["scale"]}))
    result = wizard("check", sim.write(str(tmp_path / "c.json"), count=18, seed=31),
                    "--calibration", str(shown), "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    assert json.loads(result.stdout)["worst_mg"] < 1.0


def test_means_are_checked(tmp_path):
    calibration = fitted(tmp_path)
    capture = sim.capture(count=18, seed=32)
    lines = ["ax,ay,az"]
    for pose in capture["poses"]:
        n = len(pose["samples"])
        lines.append(",".join(repr(sum(s[i] for s in pose["samples"]) / n) for i in range(3)))
    means = tmp_path / "means.csv"
    means.write_text("\n".join(lines) + "\n")
    result = wizard("check", str(means), "--means", "--units", "counts", "--calibration",
                    calibration, "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    assert json.loads(result.stdout)["count"] == 18


def test_bad_calibration_and_bad_file_exit_8(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"S": 1}')
    result = wizard("check", sim.write(str(tmp_path / "c.json")), "--calibration", str(bad))
    assert result.returncode == 8
    assert "not a calibration" in result.stderr
    result = wizard("check", str(tmp_path / "missing.json"), "--calibration", fitted(tmp_path))
    assert result.returncode == 8
