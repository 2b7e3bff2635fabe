# SPDX-License-Identifier: LGPL-2.1-or-later
"""calib-wizard thermal --fit FILE: the thermal fit offline, no daemon (issue 26).

Tables a person would make (CSV in counts, whitespace in g, the project's own
recording), the calibration's temperature from the command line or a saved
calibration, PX4's TC_A* parameters, and the bound by the datasheet.
"""

import json
import math
import os
import random
import shlex
import subprocess

import pytest

WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]
G = 9.80665
MG = G / 1000
SCALE = G / 16384
SLOPE_MG = (0.5, -0.3, 0.9)  # mg/degC, within the MPU6050's datasheet


def thermal(*args):
    return subprocess.run([*WIZARD, "thermal", *args], capture_output=True, text=True,
                          timeout=60)


def rows(low, high, n=3000, seed=1, t0=25.0, slope=SLOPE_MG):
    """Counts of a board resting z-up whose offset drifts linearly around t0."""
    rng = random.Random(seed)
    for i in range(n):
        c = low + (high - low) * i / (n - 1)
        v = [(slope[a] * (c - t0)) * MG for a in range(3)]
        v[2] += G
        yield c, [round(x / SCALE + rng.gauss(0, 4)) for x in v]


def write_csv(path, low=20.0, high=40.0, **kw):
    with open(path, "w") as f:
        f.write("# a warm-up, counts at +-2 g\ntime,ax,ay,az,temp_c\n")
        for i, (c, v) in enumerate(rows(low, high, **kw)):
            f.write(f"{i * 0.1:.1f},{v[0]},{v[1]},{v[2]},{c:.3f}\n")
    return str(path)


def test_a_csv_table_in_counts_fits_with_held_out_figures_and_px4_parameters(tmp_path):
    path = write_csv(tmp_path / "warm.csv")
    result = thermal("--fit", path, "--reference-temperature", "25", "--json")
    assert result.returncode == 0, result.stderr + result.stdout
    out = json.loads(result.stdout)
    assert out["status"] == "ok" and out["applied"] is False
    assert out["units"] == "counts"
    assert out["tied"] is True
    for a, axis in enumerate(out["drift"]["axes"]):
        assert axis["c1_mg_per_c"] == pytest.approx(SLOPE_MG[a], abs=0.05)
        assert axis["held_out_after_mg"] < axis["held_out_before_mg"]
    px4 = out["px4"]
    assert px4["TC_A_ENABLE"] == 1
    assert px4["TC_A0_TREF"] == 25
    assert px4["TC_A0_TMIN"] == pytest.approx(20, abs=0.01)
    assert px4["TC_A0_TMAX"] == pytest.approx(40, abs=0.01)
    assert px4["TC_A0_X1_2"] == pytest.approx(SLOPE_MG[2] * MG, abs=0.05 * MG)
    assert px4["TC_A0_X0_0"] == 0 and px4["TC_A0_X3_1"] == 0

    text = thermal("--fit", path, "--reference-temperature", "25")
    assert text.returncode == 0, text.stderr
    assert "held out" in text.stdout and "Offline: nothing stored" in text.stdout

    params = thermal("--fit", path, "--reference-temperature", "25", "--format", "px4")
    assert params.returncode == 0, params.stderr
    lines = [l.split("\t") for l in params.stdout.splitlines() if not l.startswith("#")]
    names = {l[2]: l for l in lines}
    assert names["TC_A_ENABLE"][3:] == ["1", "6"]
    assert float(names["TC_A0_TREF"][3]) == 25 and names["TC_A0_TREF"][4] == "9"
    assert "TC_A0_ID" in params.stdout  # the caveat: set it on the vehicle


def test_whitespace_in_g_and_the_temperature_from_a_saved_calibration(tmp_path):
    path = tmp_path / "warm.txt"
    with open(path, "w") as f:
        f.write("ax ay az temperature\n")
        for c, v in rows(22.0, 38.0, seed=2):
            f.write(" ".join(f"{x * SCALE / G:.6f}" for x in v) + f" {c:.3f}\n")
    calibration = tmp_path / "fit.json"
    calibration.write_text(json.dumps({"temperature_c": 25.0, "scale": SCALE}))
    result = thermal("--fit", str(path), "--calibration", str(calibration), "--json")
    assert result.returncode == 0, result.stderr + result.stdout
    out = json.loads(result.stdout)
    assert out["units"] == "g"
    assert out["drift"]["reference_c"] == 25
    assert any("does not state its unit" in n for n in out["notes"])


def test_a_short_cold_table_is_refused_beyond_the_envelope(tmp_path):
    # 200 s at -18.2..-13.5 degC of a board calibrated at 25 degC, drifting
    # 2 mg/degC there: 77 mg extended to 25 degC, beyond +-35 mg.
    path = write_csv(tmp_path / "cold.csv", -18.2, -13.5, n=2000, slope=(2.0, 0.2, 0.3))
    result = thermal("--fit", path, "--reference-temperature", "25", "--min-span", "4",
                     "--json")
    assert result.returncode == 1, result.stdout
    out = json.loads(result.stdout)
    assert out["status"] == "rejected"
    assert "datasheet envelope" in out["reason"]
    assert "record while the board warms or cools through 25.0 degC" in out["reason"]


def test_bad_tables_are_refused_with_the_reason(tmp_path):
    no_temp = tmp_path / "no_temp.csv"
    no_temp.write_text("ax,ay,az\n1,2,3\n")
    result = thermal("--fit", str(no_temp), "--reference-temperature", "25")
    assert result.returncode == 8, result.stderr
    assert "temperature column" in result.stderr
    missing = thermal("--fit", write_csv(tmp_path / "t.csv"))
    assert missing.returncode == 8
    assert "--reference-temperature" in missing.stderr
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    blocked = thermal("--fit", str(fifo), "--reference-temperature", "25")
    assert blocked.returncode == 8, blocked.stderr
    # Rows no sensor gives are dropped and counted, the rest fitted.
    path = write_csv(tmp_path / "spiky.csv")
    with open(path, "a") as f:
        f.write("0,99999999,0,16384,30\n0,a,b,c,30\n0,0,0,16384,900\n")
    spiky = thermal("--fit", path, "--reference-temperature", "25", "--json")
    assert spiky.returncode == 0, spiky.stderr
    assert json.loads(spiky.stdout)["dropped_rows"] == 3


def write_recording(path, version, gyro_slope_deg_s=(0.05, -0.04, 0.08), low=20.0, high=40.0,
                    n=200, seed=3):
    """An accelcal-thermal/2 (or /1) recording: 200 interval means of a board
    resting z-up, the gyro's bias moving by gyro_slope_deg_s per degC."""
    rng = random.Random(seed)
    with open(path, "w") as f:
        f.write(json.dumps({"format": "accelcal-thermal/%d" % version, "device": "mpu6050",
                            "scale": SCALE, "interval_s": 10, "started_us": 1}) + "\n")
        for i in range(n):
            c = low + (high - low) * i / (n - 1)
            v = [SLOPE_MG[a] * (c - 25) * MG + rng.gauss(0, 0.1 * MG) for a in range(3)]
            v[2] += G
            line = {"t_us": 1 + i * 10_000_000, "temp_c": round(c, 4), "v": v}
            if version == 2:
                line["g"] = [0.02 + math.radians(gyro_slope_deg_s[a]) * (c - 25)
                             + rng.gauss(0, math.radians(0.002)) for a in range(3)]
            line["n"] = 500
            f.write(json.dumps(line) + "\n")
    return str(path)


def test_a_recording_with_the_gyro_fits_its_bias_too(tmp_path):
    """accelcal-thermal/2 (issue 24): the gyro's b(T) in deg/s beside O(T);
    /1 has none; a gyro drift beyond the datasheet's +-20 deg/s is refused in
    words while the accelerometer's model stands."""
    path = write_recording(tmp_path / "v2.ndjson", 2)
    result = thermal("--fit", path, "--reference-temperature", "25", "--json")
    assert result.returncode == 0, result.stderr + result.stdout
    out = json.loads(result.stdout)
    assert out["format"] == "accelcal-thermal/2"
    gyro = out["gyro"]
    assert gyro["status"] == "ok", gyro
    for a, axis in enumerate(gyro["drift"]["axes"]):
        assert axis["c1_deg_s_per_c"] == pytest.approx((0.05, -0.04, 0.08)[a], abs=1e-3)
    assert gyro["held_out_after_deg_s"] < 0.1 * gyro["held_out_before_deg_s"]
    text = thermal("--fit", path, "--reference-temperature", "25")
    assert "The gyro's bias drift fitted from 200 intervals" in text.stdout, text.stdout
    assert "deg/s/degC" in text.stdout

    v1 = json.loads(thermal("--fit", write_recording(tmp_path / "v1.ndjson", 1),
                            "--reference-temperature", "25", "--json").stdout)
    assert v1["format"] == "accelcal-thermal/1" and v1["gyro"] is None

    # 1.5 deg/s per degC over 20 degC: 22.5 deg/s at 40 degC, beyond +-20.
    wild = write_recording(tmp_path / "wild.ndjson", 2, gyro_slope_deg_s=(1.5, 0, 0))
    out = json.loads(thermal("--fit", wild, "--reference-temperature", "25", "--json").stdout)
    assert out["status"] == "ok"
    assert out["gyro"]["status"] == "rejected"
    assert "x bias by 22.50 deg/s" in out["gyro"]["reason"], out["gyro"]
    assert "+-20 deg/s" in out["gyro"]["reason"]
