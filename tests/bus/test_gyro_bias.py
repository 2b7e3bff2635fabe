# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro's bias from the nine-pose run (issue 24), end to end over D-Bus
on the emulated MPU6050: each still pose measures it, Fit reports it with
its uncertainty, Save stores it (format accelcal-calibration/2) and a
restarted daemon loads it again."""

import json
import os

import pytest

from accelcal_bus import Client, restart_calibrated, run_poses
from daemon_fixtures import running_daemon

SCALE = 0.001064724  # in_anglvel_scale at +-2000 deg/s, the driver's default


def gyro_section(path):
    """The [gyro] section of a calibration file, and its format line."""
    section, values, fmt = None, {}, None
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line and not line.startswith(("#", ";")):
                key, value = (p.strip() for p in line.split("=", 1))
                if section == "gyro":
                    values[key] = value
                elif key == "format":
                    fmt = value
    return fmt, values


def test_with_the_gyroscope_off_the_calibration_is_as_before(bus, workdir, emu, truth):
    """gyroscope = false (the flag here): no gyro in the report, and the
    store written as format /1, byte for byte what it was before the gyro."""
    # Its own daemon and store, before the module's daemon starts (one bus name).
    own = os.path.join(workdir, "gyroscope-off")
    os.makedirs(own, exist_ok=True)
    with running_daemon(bus, own, extra=["--gyroscope", "false"]) as daemon:
        client = Client(bus.address)
        try:
            run_poses(client, emu, truth)
            report = json.loads(str(client.wizard.Fit()["report"]))
            assert report["status"] == "ok"
            assert "gyro" not in report
            client.wizard.Save()
        finally:
            client.close()
        fmt, stored = gyro_section(daemon.calibration)
        assert fmt == "accelcal-calibration/1"
        assert stored == {}


def test_the_still_poses_measure_the_gyro_bias(emu, truth, daemon, bus):
    true_bias = truth["gyro"]["bias"]
    client = Client(bus.address)  # its own: the daemon restarts at the end
    try:
        run_poses(client, emu, truth)
        report = json.loads(str(client.wizard.Fit()["report"]))
        client.wizard.Save()
    finally:
        client.close()
    assert report["status"] == "ok"
    gyro = report["gyro"]
    assert gyro["poses"] == 9 and gyro["units"] == "rad/s"
    for axis in range(3):
        # Nine means of 50 samples, 0.4 count of noise each: within a third
        # of a count of the truth, and the uncertainty says it is that small.
        assert gyro["bias"][axis] == pytest.approx(true_bias[axis], abs=0.3 * SCALE)
        assert 0 <= gyro["bias_stderr"][axis] < 0.2 * SCALE
    assert any(abs(b) > 5 * SCALE for b in gyro["bias"])  # a bias worth removing

    fmt, stored = gyro_section(daemon.calibration)
    assert fmt == "accelcal-calibration/2"
    assert [float(v) for v in stored["bias"].split()] == pytest.approx(gyro["bias"], abs=1e-15)
    assert [float(v) for v in stored["bias_stderr"].split()] == pytest.approx(
        gyro["bias_stderr"], abs=1e-15)
    assert stored["poses"] == "9"
    # A restarted daemon takes the version-2 file as its calibration.
    restart_calibrated(daemon, bus.address)
