# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro's bias against temperature (issue 24, item 3), end to end: the
real accelcald on the emulated MPU6050 whose gyro bias moves with its die
temperature (--gyro-temp-coef, tests/bus/meson.build), its store holding the
bias measured at 25 degC.  15 degC warmer the served gyro at rest drifts;
with the gyro's b(T) stored through Sensor.SetGyroThermalDrift it is back at
zero, GyroThermalCompensation says so, the rests' estimate is referred to
the calibration's temperature (the bias at 25 degC, not at 40), and empty
coefficients remove it again."""

import math
import os
import time

import dbus
import pytest

from accelcal_bus import Client, hold, reload_config, served_gyro, wait_until
from daemon_fixtures import running_daemon, seed_store
from emu_client import EmuClient

SCALE = 0.001064724  # in_anglvel_scale, rad/s per count
ERROR = "io.accelcal.Calibrator1.Error."
AMBIENT = 25.0  # degC: where the emulator's bias (and so the store's) holds
WARM = 15.0  # degC above it
REST = 3.5  # s: a rest counts from 2 s


def gyro_truth():
    return EmuClient.truth()["gyro"]


def calibration_text():
    """Identity S, zero O, made at 25 degC, the gyro's true bias there."""
    return ("[calibration]\nformat = accelcal-calibration/2\nid = 0123456789abcdef\n"
            "device = mpu6050\ncreated = 2026-12-24T10:00:00.000000Z\nmethod = test\n"
            "scale = %r\ngravity = 9.80665\ntemperature = %r\nS.row0 = 1 0 0\n"
            "S.row1 = 0 1 0\nS.row2 = 0 0 1\nO = 0 0 0\n\n[gyro]\nbias = %r %r %r\n"
            "bias_stderr = 1e-05 1e-05 1e-05\nposes = 9\n"
            % ((EmuClient.truth()["scale"], AMBIENT) + tuple(gyro_truth()["bias"])))


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    seed_store(workdir, calibration_text())
    # The calibration's bias alone first: the compensation, not the rests.
    with running_daemon(bus, workdir, config_text="[accelcald]\nrefine-gyro-bias = false\n") as d:
        yield d


def set_model(client, c1, c2=(0.0, 0.0, 0.0), reference=AMBIENT, low=AMBIENT - 5,
              high=AMBIENT + 20):
    client.sensor.SetGyroThermalDrift(dbus.Double(reference), dbus.Double(low),
                                      dbus.Double(high), dbus.Array(c1, signature="d"),
                                      dbus.Array(c2, signature="d"))


def test_a_stored_model_beyond_the_datasheet_is_not_applied(bus, workdir, emu):
    """24 deg/s of correction at 5 degC: beyond the MPU6050's +-20 deg/s, so
    the daemon loads the calibration, logs why, and leaves the gyro as the
    static calibration has it.  First: the module's daemon holds the bus name
    once it runs."""
    own = os.path.join(workdir, "beyond")
    c = 1.2 * math.pi / 180
    seed_store(own, calibration_text() + "\n[gyro-thermal]\nreference = 25\nrange = 5 45\n"
               "c1 = %r 0 0\nc2 = 0 0 0\n" % c)
    with running_daemon(bus, own) as d:
        client = Client(bus.address)
        try:
            assert client.sensor_property("Calibrated") is True
            assert client.sensor_property("GyroThermalCompensation") is False
            assert "Not applying the gyro's thermal model" in d.log_text()
            assert "x bias by 24.00 deg/s at 5.0 degC" in d.log_text()
        finally:
            client.close()


def test_the_gyro_bias_is_compensated_at_each_samples_temperature(client, emu, daemon):
    truth = gyro_truth()
    coef = truth["bias_temp_coef"]  # rad/s per degC about 25 degC
    assert max(abs(c) for c in coef) > 0.03 * math.pi / 180, coef  # the test's own setting
    emu.temperature("set", AMBIENT)
    wait_until(lambda: abs(client.sensor_property("Temperature") - AMBIENT) < 0.1, "25 degC")
    assert client.sensor_property("GyroThermalCompensation") is False
    at_ambient = served_gyro(daemon, 100)
    print("served gyro at rest at 25 degC: %s counts" % [v / SCALE for v in at_ambient])
    assert all(abs(v) < 0.5 * SCALE for v in at_ambient), at_ambient
    try:
        emu.temperature("set", AMBIENT + WARM)
        wait_until(lambda: client.sensor_property("Temperature") > AMBIENT + WARM - 0.1,
                   "the die 15 degC warmer")
        drifted = served_gyro(daemon, 100)
        expected = [c * WARM for c in coef]
        print("uncompensated at +15 degC: %s counts (the model: %s)"
              % ([v / SCALE for v in drifted], [e / SCALE for e in expected]))
        assert drifted == pytest.approx(expected, abs=0.5 * SCALE)
        assert max(abs(v) for v in drifted) > 5 * SCALE, drifted

        kept = len(client.sensor.ListHistory()[0])
        set_model(client, coef)
        # A new calibration, the one it replaces kept in the history.
        assert len(client.sensor.ListHistory()[0]) == kept + 1
        with open(daemon.calibration) as f:
            text = f.read()
        assert "\n[gyro-thermal]\nreference = 25\n" in text, text
        wait_until(lambda: client.sensor_property("GyroThermalCompensation") is True,
                   "GyroThermalCompensation")
        compensated = served_gyro(daemon, 100)
        print("compensated at +15 degC: %s counts" % [v / SCALE for v in compensated])
        assert all(abs(v) < 0.5 * SCALE for v in compensated), compensated
        # The bias shown is still the calibration's, at 25 degC.
        assert client.sensor_property("GyroBias") == pytest.approx(truth["bias"], abs=1e-12)

        # The rests, warm, are referred to 25 degC through the model: the
        # estimate is the bias at the calibration's temperature.
        reload_config(daemon, "[accelcald]\nrefine-gyro-bias = true\n")
        for face in ([1, 0, 0], [0, 1, 0], [0, 0, -1]):
            hold(emu, face)
            time.sleep(REST)
        hold(emu, [0, 0, 1])
        wait_until(lambda: client.sensor_property("GyroBiasSource") == "estimate", "the estimate")
        estimate = client.sensor_property("GyroBiasEstimate")
        print("estimate from rests at 40 degC, referred to 25: %s rad/s, truth at 25 %s"
              % (estimate, truth["bias"]))
        assert estimate == pytest.approx(truth["bias"], abs=0.3 * SCALE)
        compensated = served_gyro(daemon, 100)
        assert all(abs(v) < 0.5 * SCALE for v in compensated), compensated

        # Refused as the accelerometer's are; removed by empty arrays.
        with pytest.raises(dbus.DBusException) as e:
            set_model(client, [0.03, 0.0, 0.0])  # 1.7 deg/s per degC
        assert e.value.get_dbus_name() == ERROR + "InvalidArgs"
        assert "gyro-thermal" in e.value.get_dbus_message()
        with pytest.raises(dbus.DBusException) as e:
            set_model(client, [0.0, 0.0], [0.0, 0.0, 0.0])
        assert e.value.get_dbus_name() == ERROR + "InvalidArgs"
        set_model(client, [], [])
        wait_until(lambda: client.sensor_property("GyroThermalCompensation") is False,
                   "no compensation")
        with open(daemon.calibration) as f:
            assert "[gyro-thermal]" not in f.read()
    finally:
        emu.temperature("set", AMBIENT)
        reload_config(daemon, "[accelcald]\nrefine-gyro-bias = false\n")
