# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard on public recordings nobody on this team wrote (../shared/data/real).

$CALIB_WIZARD is the binary under test, $ACCELCAL_REAL_DATA the data directory
(see its ORIGIN.md).  In the real-data suite: a source tree alone does not
have the data.
"""

import json
import os
import shlex
import subprocess

import pytest

WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]
DATA = os.environ.get("ACCELCAL_REAL_DATA", "")


def wizard(*args):
    return subprocess.run([*WIZARD, *args], capture_output=True, text=True, timeout=120)


def data(name):
    path = os.path.join(DATA, name)
    assert os.path.exists(path), "the real-data suite needs %s" % path
    return path


def test_imu_tk_xsens_without_options_says_what_to_pass():
    # Offset-binary counts of an unknown scale: one message, not forty.
    result = wizard("fit", data("imu_tk_xsens/xsens_acc.mat"))
    assert result.returncode == 1
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    assert len(lines) == 1, result.stdout
    assert "pass --scale" in lines[0], lines[0]
    assert "only 0 of" not in result.stdout


def test_imu_tk_xsens_fits_with_its_units():
    # imu_tk's own settings: g = 9.81744, counts around 32768, ~0.0024 m/s^2 per count.
    result = wizard("fit", data("imu_tk_xsens/xsens_acc.mat"), "--units", "counts",
                    "--count-offset", "32768", "--scale", "0.00242", "--g", "9.81744", "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["units"] == "counts" and report["count_offset"] == 32768
    assert len(report["poses"]) >= 30
    assert report["repeats"] > 0
    assert report["loo_rms"] < 0.5 * 9.80665e-3
    # imu_tk's bias, b = (33124.2, 33275.2, 32364.4) counts, within a count.
    for i, b in enumerate((33124.2, 33275.2, 32364.4)):
        assert report["O"][i] / 0.00242 + 32768 == pytest.approx(b, abs=1.0)
    print("xsens: %d poses, %d distinct, residual %.3f mg, loo %.3f mg, repeat spread %.3f mg" % (
        len(report["poses"]), report["distinct"], report["residual_rms"] / 9.80665e-3,
        report["loo_rms"] / 9.80665e-3, report["repeat_spread"] / 9.80665e-3))


def test_imu_tk_t265_fits_in_metres_per_second2():
    # The fork's settings: g = 9.8016, values in m/s^2 (detected; stated here).
    result = wizard("fit", data("imu_tk_t265/t265_acc.mat"), "--units", "m/s2",
                    "--g", "9.8016", "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["units"] == "m/s2"
    # Six faces only, each repeated: fitted, and the report says on what.
    assert report["distinct"] == 6 and report["repeats"] > 30
    assert any("distinct orientations" in w for w in report["warnings"])
    assert report["residual_rms"] < 1.0 * 9.80665e-3
    # imu_tk's reported bias (-0.19119, 0.57394, -0.231325) m/s^2, to a few mg.
    for i, b in enumerate((-0.19119, 0.57394, -0.231325)):
        assert report["O"][i] == pytest.approx(b, abs=0.01)
    print("t265: %d poses, %d distinct, residual %.3f mg, repeat spread %.3f mg" % (
        len(report["poses"]), report["distinct"], report["residual_rms"] / 9.80665e-3,
        report["repeat_spread"] / 9.80665e-3))


def test_check_scores_the_later_mpu6050_captures(tmp_path):
    # Fitted on its ten-pose recording (Mendoza, 32.89 S, ~750 m) ...
    fit = wizard("fit", data("mpu6050_tomisuarez2/example_data_calibration.csv"),
                 "--latitude", "-32.89", "--altitude", "750", "--json")
    assert fit.returncode == 0, fit.stdout
    calibration = tmp_path / "fit.json"
    calibration.write_text(fit.stdout)
    # ... and checked on the later captures of the same sensor: 1-2 mg.
    errors = []
    for name in ("imu_static_test.csv", "imu_90_x_rot.csv"):
        result = wizard("check", data("mpu6050_tomisuarez2/" + name), "--calibration",
                        str(calibration), "--json")
        assert result.returncode == 0, result.stdout + result.stderr
        report = json.loads(result.stdout)
        assert report["count"] >= 1
        errors += [o["error_mg"] for o in report["orientations"]]
    assert len(errors) == 3
    rms = (sum(e * e for e in errors) / len(errors)) ** 0.5
    assert 0.5 < rms < 2.5 and max(abs(e) for e in errors) < 3.0, errors
    print("tomisuarez2 later captures: %s mg; RMS %.2f mg" % (
        ", ".join("%+.2f" % e for e in errors), rms))
    # A factory bound: 1.5 mg fails on the worse of them.
    strict = wizard("check", data("mpu6050_tomisuarez2/imu_90_x_rot.csv"), "--calibration",
                    str(calibration), "--max-mg", "1.5")
    assert strict.returncode == 1 and "FAIL" in strict.stdout


def test_t265_gyro_from_its_own_file():
    # imu_tk keeps the gyro in a file of its own, row for row with the accelerometer's.
    result = wizard("fit", data("imu_tk_t265/t265_acc.mat"),
                    "--gyro-file", data("imu_tk_t265/t265_gyr.mat"), "--gyro-units", "rad/s",
                    "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    gyro = json.loads(result.stdout)["gyro"]
    assert gyro["units"] == "rad/s" and gyro["file_units"] == "rad/s" and gyro["rests"] > 30
    # imu_tk's bias over the first 50 s: (0.00335, -0.00136, -0.00354) rad/s.
    for ours, theirs in zip(gyro["bias"], (0.00335198, -0.00136361, -0.00353717)):
        assert ours == pytest.approx(theirs, abs=7e-4)
    held_out = gyro["held_out"]
    # Applied only when it beats the uncorrected gyro on moves it did not use.
    assert gyro["scale_applies"] == (gyro["determined"] and held_out["rms_error_deg"] <
                                     held_out["rms_error_uncorrected_deg"])
    assert gyro["verdict"].startswith("applies" if gyro["scale_applies"] else "not applied")
    text = wizard("fit", data("imu_tk_t265/t265_acc.mat"),
                  "--gyro-file", data("imu_tk_t265/t265_gyr.mat"), "--gyro-units", "rad/s")
    assert text.returncode == 0, text.stderr
    assert "Gyroscope (" in text.stdout and "scale and misalignment: " in text.stdout
    print("t265 gyro: " + gyro["verdict"])


def test_mpu6050_gyro_columns_guessed_and_said():
    result = wizard("fit", data("mpu6050_tomisuarez2/example_data_calibration.csv"), "--gyro",
                    "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    gyro = json.loads(result.stdout)["gyro"]
    assert gyro["units"] == "rad/s" and gyro["file_units"] == "counts"
    assert any("--gyro-units" in w for w in gyro["warnings"])
    assert not gyro["determined"] and not gyro["scale_applies"]
    assert any(u.startswith("the scale of z") for u in gyro["undetermined"])


def test_gyro_asked_of_a_recording_without_one():
    result = wizard("fit", data("imu_tk_xsens/xsens_acc.mat"), "--units", "counts",
                    "--count-offset", "32768", "--scale", "0.00242", "--gyro")
    assert result.returncode == 8, result.stdout + result.stderr  # ExitCode::BadInput
    assert "no gyroscope columns" in result.stderr


def test_gyro_file_that_does_not_pair_is_refused(tmp_path):
    short = tmp_path / "short_gyro.mat"
    with open(data("imu_tk_t265/t265_gyr.mat"), encoding="utf-8") as full:
        short.write_text("".join(line for _, line in zip(range(1000), full)))
    result = wizard("fit", data("imu_tk_t265/t265_acc.mat"), "--gyro-file", str(short))
    assert result.returncode == 8, result.stdout + result.stderr  # ExitCode::BadInput
    assert "row for row" in result.stderr


def test_noise_of_a_still_mpu6050():
    result = wizard("noise", data("mpu6050_tomisuarez2/imu_static_test.csv"), "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert report["rate_hz"] == 100
    assert len(report["gyro"]["axes"]) == 3 and report["gyro"]["file_units"] == "counts"
    for axis in report["accel"]["axes"]:
        assert 200 < axis["white_noise_ug_per_sqrt_hz"] < 800
    text = wizard("noise", data("mpu6050_tomisuarez2/imu_static_test.csv"))
    assert text.returncode == 0, text.stderr
    assert "angle random walk" in text.stdout and "datasheet" in text.stdout

