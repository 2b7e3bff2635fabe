# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro's scale and misalignment from the nine-pose run (issue 24, item
4), end to end over D-Bus on the emulated MPU6050, whose gyro reads
W = G w + b (G: scale errors on the diagonal, misalignment off it; the
truth file has it): the board is turned between the poses (the emulator's
`turn`, whose rates the gyro reads), the wizard keeps the gyro over each
move, Fit fits T K from them with the calibrated accelerometer as the
reference and measures it on moves it did not use, Save stores it (format
accelcal-calibration/3) and the daemon serves W = T K (v - b).  Moves that
never turn the board about z leave z's scale undetermined: the report and
Finished say so and what to do, and nothing but the bias is stored."""

import json
import time

import dbus
import pytest

from accelcal_bus import Client, Readings, capture_and_wait, wait_until

TURN_S = 1.0  # s a turn takes: 50 whole periods at the daemon's 50 Hz, exact in the emulator
SETTLE = 0.4  # s after a turn: its samples reach the daemon before the next command
RATE_HZ = 50


def store_sections(path):
    """{section: {key: value}} of a calibration file, and its format line."""
    sections, section = {}, None
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = sections.setdefault(line.strip("[]"), {})
            elif "=" in line and not line.startswith(("#", ";")) and section is not None:
                key, value = (p.strip() for p in line.split("=", 1))
                section[key] = value
    return sections


def about_every_axis(at, to):
    """Stops that make the half turns turn about x and y (through +Y, +Z);
    the rest go the shortest way (about z among them)."""
    if sum(a * b for a, b in zip(at, to)) < -0.9:
        return [[0, 1, 0]] if at[2] != 0 else [[0, 0, 1]]
    return []


def never_about_z(at, to):
    """Through +Z up: every turn has z vertical at one end, so it turns the
    board about a level axis, never about z."""
    if abs(at[2]) > 0.99 or abs(to[2]) > 0.99:
        return []
    return [[0, 0, 1]]


def turned_run(client, emu, truth, via, seconds=2.0):
    """The nine poses in order, the board turned between them (through the
    stops via(at, to) gives) and each captured once still; ends with Fit's
    report and the Finished message."""
    client.start(poses=dbus.UInt32(9), seconds=dbus.Double(seconds),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
    at = None
    for pose in range(1, 10):
        direction = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(pose))[2]]
        if at is None:
            emu.orient(*direction)  # before the first pose: no move is kept yet
            time.sleep(SETTLE)
        else:
            for stop in via(at, direction) + [direction]:
                emu.turn(*stop, TURN_S)
                time.sleep(TURN_S + SETTLE)
        outcome, reason = capture_and_wait(client, pose)
        assert outcome == "captured", reason
        at = direction
    finished = len(client.signals_named("Finished"))
    report = json.loads(str(client.wizard.Fit()["report"]))
    wait_until(lambda: len(client.signals_named("Finished")) > finished, "Finished")
    return report, client.signals_named("Finished")[-1]


def test_turns_about_every_axis_recover_the_gyros_scale_and_misalignment(
        emu, truth, daemon, client):
    report, (ok, message) = turned_run(client, emu, truth, about_every_axis)
    assert report["status"] == "ok"
    gyro = report["gyro"]
    print(json.dumps(gyro, indent=1))
    assert gyro["moves"] == 8 and gyro["moves_dropped"] == 0 and gyro["warnings"] == []
    assert all(r > 150 for r in gyro["rotation_deg"]), gyro["rotation_deg"]
    assert gyro["determined"] is True, gyro["undetermined"]
    assert gyro["scale_applies"] is True, gyro["verdict"]
    assert gyro["verdict"].startswith("applies: ")
    held = gyro["held_out"]
    assert held["moves"] == 8 and held["folds"] == 8  # leave-one-move-out
    # A 2.5 % gain turns a half turn 4.5 degrees wrong; fitted, what is left
    # on the moves not used is the rests' gravity noise, hundredths.
    assert held["rms_error_uncorrected_deg"] > 1.0
    assert held["rms_error_deg"] < 0.2 * held["rms_error_uncorrected_deg"]
    assert ok and "the gyro's scale and misalignment: applies" in message, message

    # T K against the truth: the emulator's accelerometer has a symmetric
    # S_true, so its calibrated frame is the sensor's and T K G = I.
    gain = truth["gyro"]["gain"]
    tk = [[gyro["misalignment"][r][c] * gyro["scale"][c] for c in range(3)] for r in range(3)]
    tkg = [[sum(tk[r][k] * gain[k][c] for k in range(3)) for c in range(3)] for r in range(3)]
    worst = max(abs(tkg[r][c] - (r == c)) for r in range(3) for c in range(3))
    print("T K G worst distance from I: %.2e" % worst)
    # Measured 6.1e-4, 7.1e-4 and 5.7e-4 (emulator seeds 1, 2, 3; held out
    # 0.05-0.10 degrees against 1.8-2.2): the rests' gravity (2 s of 50 Hz)
    # and the accelerometer's own fit, no more.  The bound is four times
    # that, and below the 0.5 % a fit must resolve to be applied.
    assert worst < 3e-3, (tk, gain)

    client.wizard.Save()
    wait_until(lambda: client.wizard_property("State") == "idle", "the save")
    sections = store_sections(daemon.calibration)
    assert sections["calibration"]["format"] == "accelcal-calibration/3"
    stored = sections["gyro"]
    assert [float(v) for v in stored["scale"].split()] == gyro["scale"]
    for row in range(3):
        assert [float(v) for v in stored["misalignment.row%d" % row].split()] == \
            gyro["misalignment"][row]
    # D-Bus shows what is applied.
    assert client.sensor_property("GyroScale") == gyro["scale"]
    assert client.sensor_property("GyroMisalignment") == \
        [v for row in gyro["misalignment"] for v in row]

    # The served gyro over a spin about all three axes at once integrates
    # to the true angle; the gyro's own gain (bias removed) would not.
    w = [0.8, -0.6, 0.5]  # rad/s
    spin_s = 2.0
    true_angle = [v * spin_s for v in w]
    uncorrected = [sum(truth["gyro"]["gain"][i][j] * true_angle[j] for j in range(3))
                   for i in range(3)]
    r = Readings(daemon.socket)
    try:
        r.send({"cmd": "watch", "gyro": True})
        for _ in range(25):  # what was queued before
            r.line_of("ACCEL")
        emu.rotate(*w, spin_s)
        rows = [r.line_of("ACCEL") for _ in range(int(5 * RATE_HZ))]
    finally:
        r.close()
    served = [sum(row[k] for row in rows) / RATE_HZ for k in ("gx", "gy", "gz")]
    served_error = sum((a - b) ** 2 for a, b in zip(served, true_angle)) ** 0.5
    gain_error = sum((a - b) ** 2 for a, b in zip(uncorrected, true_angle)) ** 0.5
    print("spin of %.3f rad: served off by %.5f rad, the gain alone by %.5f" %
          (sum(v * v for v in true_angle) ** 0.5, served_error, gain_error))
    assert gain_error > 0.02
    assert served_error < 0.25 * gain_error


def test_turns_never_about_z_say_so_and_store_no_scale(emu, truth, daemon, client):
    report, (ok, message) = turned_run(client, emu, truth, never_about_z)
    assert report["status"] == "ok"
    gyro = report["gyro"]
    print(json.dumps(gyro, indent=1))
    assert gyro["moves"] == 8
    assert gyro["determined"] is False and gyro["scale_applies"] is False
    assert any(u.startswith("the scale of z") for u in gyro["undetermined"]), gyro["undetermined"]
    advice = "turn the board about its z axis between poses, with that axis level"
    assert gyro["verdict"].startswith("not applied: the moves do not determine the scale of z")
    assert advice in gyro["verdict"], gyro["verdict"]
    assert ok and advice in message, message

    client.wizard.Save()
    wait_until(lambda: client.wizard_property("State") == "idle", "the save")
    sections = store_sections(daemon.calibration)
    assert sections["calibration"]["format"] == "accelcal-calibration/2"
    assert set(sections["gyro"]) == {"bias", "bias_stderr", "poses"}
    assert client.sensor_property("GyroScale") == []
    assert client.sensor_property("GyroMisalignment") == []
