# SPDX-License-Identifier: LGPL-2.1-or-later
"""The gyro's bias as the daemon says it subtracts it (Sensor.GyroBias on
D-Bus), for tests that check the readings socket's uncorrected gyro
(protocol minor 4) against the served one."""
import dbus

# The emulated MPU6050's in_anglvel_scale, rad/s per count (tests/emulator).
EMULATED_ANGLVEL_SCALE = 0.001064724


def gyro_bias(address):
    """Sensor.GyroBias of the accelcald on the bus at `address`, rad/s."""
    bus = dbus.bus.BusConnection(address)
    try:
        sensor = bus.get_object("io.accelcal.Calibrator1", "/io/accelcal/Calibrator1",
                                introspect=False)
        return [float(v) for v in dbus.Interface(sensor, dbus.PROPERTIES_IFACE).Get(
            "io.accelcal.Calibrator1.Sensor", "GyroBias")]
    finally:
        bus.close()


def with_one_bias(address, take):
    """take() run while GyroBias stays the same (the daemon's refinement may
    settle on another when a rest ends): (its result, the bias).  take()
    should leave out its first few readings, which may be older than the
    first look."""
    for _ in range(5):
        before = gyro_bias(address)
        result = take()
        if gyro_bias(address) == before:
            return result, before
    raise AssertionError("GyroBias kept changing")


def check_gyro_raw(gyro, graw, gcounts, bias, tolerance, scale=EMULATED_ANGLVEL_SCALE):
    """The uncorrected gyro is the served one plus the bias, and the counts
    times the scale, each within what the wire (and any printing) rounded."""
    assert all(isinstance(c, int) for c in gcounts), gcounts
    for axis in range(3):
        assert abs(graw[axis] - gyro[axis] - bias[axis]) <= tolerance, (axis, graw, gyro, bias)
        assert abs(graw[axis] - gcounts[axis] * scale) <= tolerance, (axis, graw, gcounts)
