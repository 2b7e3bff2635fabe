# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard fit: the offline pipeline on simulated captures and bad files.

$CALIB_WIZARD is the binary under test; no daemon is involved.
"""

import json
import os
import shlex
import subprocess
import sys

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import simulated_capture as sim  # noqa: E402

# A cross build runs the binary through meson's exe_wrapper (qemu-user).
WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]


def fit(*args):
    return subprocess.run([*WIZARD, "fit", *args], capture_output=True, text=True, timeout=60)


def test_nine_pose_capture_recovers_s_and_o(tmp_path):
    path = sim.write(str(tmp_path / "nine.json"))
    result = fit(path, "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["status"] == "ok"
    for i in range(3):
        assert report["O"][i] == pytest.approx(sim.O_TRUE[i], abs=0.01)
        for j in range(3):
            assert report["S"][i][j] == pytest.approx(sim.S_TRUE[i][j], abs=2e-3)
    assert report["g"] == pytest.approx(sim.GRAVITY)
    assert len(report["poses"]) == 9
    assert 1 < report["conditioning"] < 50
    # Nine poses cannot estimate their own accuracy: no leave-one-out figure.
    assert "loo_rms" not in report


def test_eighteen_poses_give_a_leave_one_out_estimate(tmp_path):
    path = sim.write(str(tmp_path / "eighteen.json"), count=18)
    result = fit(path, "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert len(report["poses"]) == 18
    assert 0 < report["loo_rms"] < 0.01  # m/s^2: about a milli-g at most
    assert 0 < report["loo_expected_rms"] < 0.01


def test_human_output_explains_the_result(tmp_path):
    path = sim.write(str(tmp_path / "nine.json"))
    result = fit(path)
    assert result.returncode == 0, result.stderr
    assert "Calibration from 9 poses" in result.stdout
    assert "S = [" in result.stdout and "O = [" in result.stdout
    assert "cannot estimate their own" in result.stdout
    assert "Design conditioning" in result.stdout


def test_gravity_option_overrides_the_capture(tmp_path):
    path = sim.write(str(tmp_path / "nine.json"))
    report = json.loads(fit(path, "--json", "--g", "9.80665").stdout)
    assert report["g"] == pytest.approx(9.80665)
    assert report["g_source"] == "option"


def test_a_moving_pose_is_rejected_with_its_number(tmp_path):
    path = sim.write(str(tmp_path / "moving.json"), moving_pose=4)
    result = fit(path, "--json")
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert report["status"] == "rejected"
    assert report["reason"]
    assert any(r["pose"] == 4 for r in report["rejections"]), report
    human = fit(path)
    assert human.returncode == 1
    assert "Calibration rejected" in human.stdout
    assert "pose 4" in human.stdout


def test_a_design_without_tilts_is_rejected(tmp_path):
    capture = sim.capture()
    capture["poses"] = capture["poses"][:6]
    path = tmp_path / "faces.json"
    path.write_text(json.dumps(capture))
    result = fit(str(path), "--json")
    assert result.returncode == 1
    assert json.loads(result.stdout)["status"] == "rejected"


def test_a_file_that_is_not_a_capture_exits_8_with_the_reason(tmp_path):
    path = tmp_path / "garbage.json"
    path.write_text('{"format": "something-else/9", "poses": []}')
    result = fit(str(path))
    assert result.returncode == 8
    assert "format" in result.stderr
    result = fit(str(path), "--json")
    assert result.returncode == 8
    assert json.loads(result.stdout)["status"] == "error"


def test_a_missing_file_exits_8(tmp_path):
    result = fit(str(tmp_path / "nope.json"))
    assert result.returncode == 8
    assert "nope.json" in result.stderr
