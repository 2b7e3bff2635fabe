# SPDX-License-Identifier: LGPL-2.1-or-later
"""Hardware offsets (accelcald.conf: hardware-offsets = true) end to end over
D-Bus on the emulated MPU6050, whose in_accel_{x,y,z}_calibbias behave as the
chip's offset registers: a Save moves the fitted offset into them, the next
start after a power cycle restores them, and Reset puts the factory trim
back; accelcald's own readings stay right throughout."""

import json
import math
import os
import socket

import pytest

from accelcal_bus import Client, read_store, wait_until
from daemon_fixtures import running_daemon
from test_calibration import TOLERANCE, held_out_directions, hold, run_poses

DEV = "/sys/bus/iio/devices/iio:device0"
FACTORY = [-2915, 1601, 1234]  # the emulator's trim (mpu6050_tree.ACCEL_FACTORY_OFFSETS)


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    with running_daemon(bus, workdir, config_text="[accelcald]\nhardware-offsets = true\n") as d:
        yield d


def calibbias():
    out = []
    for axis in "xyz":
        with open(os.path.join(DEV, "in_accel_%s_calibbias" % axis)) as f:
            out.append(int(f.read().replace("\0", "").strip()))
    return out


def registers(text):
    return [int(v) for v in text.split()]


class RawReadings:
    """A socket client asking for raw counts too."""

    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(20)
        self.sock.connect(path)
        self.file = self.sock.makefile("rb")
        json.loads(self.file.readline())  # HELLO
        self.sock.sendall(b'{"cmd":"watch","raw":true}\n')

    def means(self, count):
        """Mean corrected reading (m/s^2) and mean raw counts of `count`
        samples that carry both."""
        got = []
        while len(got) < count:
            line = json.loads(self.file.readline())
            if line.get("class") == "ACCEL" and "counts" in line:
                got.append(line)
        corrected = [sum(s[k] for s in got) / count for k in "xyz"]
        counts = [sum(s["counts"][i] for s in got) / count for i in range(3)]
        return corrected, counts

    def close(self):
        self.file.close()
        self.sock.close()


def check_readings(daemon, emu, truth, directions):
    """accelcald's corrected readings at orientations the fit never saw, and
    its raw counts equal to what the chip outputs with its registers."""
    g = truth["gravity"]
    readings = RawReadings(daemon.socket)
    try:
        for direction in directions:
            hold(emu, direction)
            readings.means(10)  # what was queued before the move
            corrected, counts = readings.means(100)
            error = math.sqrt(sum((corrected[k] - g * direction[k]) ** 2 for k in range(3)))
            assert error < TOLERANCE, "held-out %s: error %.5f m/s^2" % (direction, error)
            expected = emu.status()["true_counts"]
            assert counts == pytest.approx(expected, abs=15)  # noise ~30 counts/sample
    finally:
        readings.close()


def test_save_restore_at_start_and_reset(emu, truth, daemon):
    # Not the `client` fixture: the daemon restarts below, and a proxy is
    # bound to the unique name it had.
    clients = []

    def connect():
        clients.append(Client(daemon.bus.address))
        return clients[-1]

    try:
        save_restore_and_reset(connect, emu, truth, daemon)
    finally:
        for c in clients:
            c.close()


def save_restore_and_reset(connect, emu, truth, daemon):
    client = connect()
    assert calibbias() == FACTORY, "nothing written before a Save"
    run_poses(client, emu, truth)
    client.wizard.Fit()
    client.wizard.Save()

    S, O, fields = read_store(daemon.calibration)
    with open(daemon.calibration) as f:
        assert "\n[hardware-offsets]\n" in f.read()
    assert registers(fields["factory"]) == FACTORY
    written = registers(fields["written"])
    # What the registers took off: the fitted offset, in steps of 2 units
    # of 1/2048 g (16 counts at +-2 g); the store keeps the rest.
    scale = truth["scale"]
    for i in range(3):
        delta = written[i] - FACTORY[i]
        assert delta % 2 == 0, "bit 0 is the chip's"
        assert abs(O[i]) <= 8 * scale + 1e-9, "residual above half a step"
        fitted = O[i] - delta * 8 * scale  # the offset at the factory trim
        assert fitted == pytest.approx(truth["O_true"][i], abs=0.01)
    assert calibbias() == written
    assert emu.status()["offset_counts"] == [8 * (w - f) for w, f in zip(written, FACTORY)]
    assert client.sensor_property("Offset") == pytest.approx(O, abs=1e-12)
    check_readings(daemon, emu, truth, held_out_directions(3))

    # A power cycle resets the registers; accelcald restores them at start.
    daemon.stop()
    emu.unplug()
    emu.plug()
    assert calibbias() == FACTORY
    daemon.start()
    wait_until(lambda: calibbias() == written, "the registers to be restored at start")
    client = connect()
    assert client.sensor_property("Calibrated") is True
    assert client.sensor_property("CalibrationError") == ""
    assert client.sensor_property("Offset") == pytest.approx(O, abs=1e-12)
    check_readings(daemon, emu, truth, held_out_directions(2, seed=7))

    # The device coming back (a rebind: the trim again) is restored too.
    emu.unplug()
    emu.plug()
    wait_until(lambda: calibbias() == written, "the registers to be restored on return")

    # Reset: the factory trim back, the store gone, readings uncorrected.
    client.sensor.Reset()
    assert calibbias() == FACTORY
    assert emu.status()["offset_counts"] == [0, 0, 0]
    assert not os.path.exists(daemon.calibration)
    assert client.sensor_property("Calibrated") is False
    wait_until(lambda: client.sensor_property("State") == "streaming", "streaming again")
    hold(emu, [0, 0, 1])
    corrected, raw, _ = client.sensor.GetReading()
    assert list(corrected) == list(raw)
