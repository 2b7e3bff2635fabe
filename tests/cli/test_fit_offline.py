# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard fit: the offline pipeline on simulated captures and bad files.

$CALIB_WIZARD is the binary under test; no daemon is involved.
"""

import json
import math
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


# Issue 13: each message a new user met, as a regression test.

def test_one_short_row_is_dropped_and_counted_not_the_file(tmp_path):
    capture = sim.capture(count=18)
    capture["poses"][3]["samples"][10] = [1, 2]
    capture["poses"][3]["samples"][11] = [1, 2, 3, 4]
    capture["poses"][5]["samples"][0] = "x"
    path = tmp_path / "short.json"
    path.write_text(json.dumps(capture))
    result = fit(str(path), "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["poses"][3]["dropped"] == 2
    assert report["poses"][3]["total"] == 300
    assert report["poses"][5]["dropped"] == 1
    assert any("pose 4" in w and "dropped 2" in w for w in report["warnings"])


def test_two_samples_say_too_few_not_invalid(tmp_path):
    capture = sim.capture()
    capture["poses"] = [{"label": "a", "samples": p["samples"][:2]} for p in capture["poses"]]
    path = tmp_path / "valid-nine.json"
    path.write_text(json.dumps(capture))
    result = fit(str(path), "--json")
    assert result.returncode == 1
    reasons = [r["reason"] for r in json.loads(result.stdout)["rejections"]]
    assert reasons and all("only 2 valid samples: a pose needs at least 20" in r
                           for r in reasons), reasons
    assert not any("of 2" in r for r in reasons)


def test_bad_json_gives_our_message(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"format": "accelcal-capture/1",\n "scale": 0.000598,\n "poses": [}')
    result = fit(str(path))
    assert result.returncode == 8
    assert "not valid JSON at line 3" in result.stderr, result.stderr
    for library in ("syntax error", "parse_error", "last read", "json.exception"):
        assert library not in result.stderr


def test_a_wrong_unit_gives_one_message_naming_the_option(tmp_path):
    # A recording in g with no unit stated, told it is counts.
    rows = ["Fs,50", "ax,ay,az"]
    for direction in sim.design(18):
        for n in range(150):
            rows.append(",".join("%.6f" % (x + 0.0005 * ((n * 7 + i) % 5 - 2))
                                 for i, x in enumerate(direction)))
        for n in range(40):  # turning to the next pose
            rows.append(",".join("%.6f" % (0.5 * math.sin(n + i)) for i in range(3)))
    path = tmp_path / "in-g.csv"
    path.write_text("\n".join(rows) + "\n")
    result = fit(str(path), "--units", "counts")
    assert result.returncode == 1
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    assert len(lines) == 1, result.stdout
    assert "not gravity" in lines[0] and "pass --units g" in lines[0], lines[0]
    # Unstated, the unit is detected and said.
    detected = fit(str(path), "--json")
    assert detected.returncode == 0, detected.stdout
    report = json.loads(detected.stdout)
    assert report["units"] == "g"
    assert any("taken as g" in w for w in report["warnings"])


def test_means_are_fitted_with_a_warning(tmp_path):
    capture = sim.capture(count=18)
    lines = ["ax,ay,az"]
    for pose in capture["poses"]:
        n = len(pose["samples"])
        lines.append(",".join("%.7f" % (sum(s[i] for s in pose["samples"]) / n * sim.SCALE)
                              for i in range(3)))
    path = tmp_path / "means.csv"
    path.write_text("\n".join(lines) + "\n")
    result = fit(str(path), "--means", "--units", "m/s2", "--json")
    assert result.returncode == 0, result.stdout
    report = json.loads(result.stdout)
    assert len(report["poses"]) == 18
    assert any("stillness" in w for w in report["warnings"])
    for i in range(3):
        assert report["O"][i] == pytest.approx(sim.O_TRUE[i], abs=0.01)


def test_repeats_are_kept_and_their_spread_reported(tmp_path):
    capture = sim.capture(count=18)
    again = sim.capture(count=18, seed=11)
    capture["poses"] += again["poses"][:6]  # the six faces a second time
    path = tmp_path / "repeats.json"
    path.write_text(json.dumps(capture))
    result = fit(str(path), "--json")
    assert result.returncode == 0, result.stdout
    report = json.loads(result.stdout)
    assert report["repeats"] == 6 and report["distinct"] == 18
    assert 0 < report["repeat_spread"] < 0.005
    assert [p["repeat_of"] for p in report["poses"][18:]] == [1, 2, 3, 4, 5, 6]
    human = fit(str(path))
    assert "Repeats: 6 of the 24 poses" in human.stdout


def test_control_characters_in_a_file_are_not_printed_raw(tmp_path):
    capture = sim.capture(moving_pose=2)
    capture["poses"][1]["label"] = "evil\x1b]0;owned\x07\nforged line \x9b31m"
    path = tmp_path / "evil.json"
    path.write_text(json.dumps(capture))
    result = fit(str(path))
    assert result.returncode == 1
    for raw in ("\x1b", "\x07", "\x9b", "\nforged"):
        assert raw not in result.stdout, repr(result.stdout)
    assert "evil\\x1b]0;owned\\x07\\nforged line \\u009b31m" in result.stdout, result.stdout
    # A recording's bad field, quoted in an error, is escaped too.
    bad = tmp_path / "evil.csv"
    bad.write_text("Fs,50\nax,ay,az\n1,\x1b[2J,3\n")
    result = fit(str(bad))
    assert result.returncode == 8
    assert "\x1b" not in result.stderr and "\\x1b[2J" in result.stderr, repr(result.stderr)


def test_noise_of_a_recording_that_never_rests_long_enough(tmp_path):
    moving = tmp_path / "moving.csv"
    rows = ["Fs,100", "ax,ay,az,gx,gy,gz"]
    # Turning the whole time: every 2 s a new orientation, never 10 s still.
    for i in range(3000):
        face = (i // 200) % 3
        a = [0, 0, 0]
        a[face] = 16384
        rows.append("%d,%d,%d,%d,%d,%d" % (a[0] + i % 7, a[1] + i % 5, a[2] + i % 3, 3, -2, 1))
    moving.write_text("\n".join(rows) + "\n")
    result = subprocess.run([*WIZARD, "noise", str(moving)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 1, result.stdout + result.stderr
    assert "no rest of 10 s or more" in result.stderr


def test_noise_of_white_noise_is_its_density(tmp_path):
    """A still board with white noise of known density: the figures are it."""
    import random
    rng = random.Random(952)
    rate, seconds = 100, 120
    accel_counts, gyro_counts = 6.0, 3.0  # per-sample sigma, counts
    rows = ["Fs,%d" % rate, "ax,ay,az,gx,gy,gz"]
    for _ in range(rate * seconds):
        rows.append("%d,%d,%d,%d,%d,%d" % (
            round(rng.gauss(0, accel_counts)), round(rng.gauss(0, accel_counts)),
            16384 + round(rng.gauss(0, accel_counts)),
            -400 + round(rng.gauss(0, gyro_counts)), 150 + round(rng.gauss(0, gyro_counts)),
            round(rng.gauss(-80, gyro_counts))))
    still = tmp_path / "still.csv"
    still.write_text("\n".join(rows) + "\n")
    result = subprocess.run([*WIZARD, "noise", str(still), "--json"], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["gyro"]["file_units"] == "counts"  # whole numbers, said
    assert any("--gyro-units" in w for w in report["gyro"]["warnings"])
    # Density = sigma / sqrt(rate); counts are 1/16384 g and 1/131 deg/s.
    accel_ug = accel_counts / 16384 / math.sqrt(rate) * 1e6
    gyro_deg = gyro_counts / 131 / math.sqrt(rate)
    for axis in report["accel"]["axes"]:
        assert axis["white_noise_ug_per_sqrt_hz"] == pytest.approx(accel_ug, rel=0.1)
    for axis in report["gyro"]["axes"]:
        assert axis["white_noise_deg_s_per_sqrt_hz"] == pytest.approx(gyro_deg, rel=0.1)
        assert axis["white_noise"] == pytest.approx(gyro_deg * 60, rel=0.1)


def test_noise_gyro_file_that_is_a_fifo_is_refused_at_once(tmp_path):
    """A FIFO in place of the gyro file: refused, never waited on."""
    still = tmp_path / "still.csv"
    still.write_text("Fs,100\nax,ay,az\n" + "1,2,16384\n" * 2000)
    fifo = tmp_path / "gyro.mat"
    os.mkfifo(fifo)
    result = subprocess.run([*WIZARD, "noise", str(still), "--gyro-file", str(fifo)],
                            capture_output=True, text=True, timeout=10)
    assert result.returncode == 8, result.stdout + result.stderr  # ExitCode::BadInput
    assert "regular file" in result.stderr, result.stderr


def test_gyro_asked_of_a_means_file_is_refused(tmp_path):
    means = tmp_path / "means.csv"
    means.write_text("ax,ay,az\n0,0,1\n0,1,0\n1,0,0\n")
    result = fit(str(means), "--means", "--gyro")
    assert result.returncode == 8, result.stdout + result.stderr  # ExitCode::BadInput
    assert "not from a file of pose means" in result.stderr
