# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald's D-Bus API on a private bus, against the emulated MPU6050:
properties, readings, introspection, argument checking, ownership and
authorization.  The full calibration is in test_calibration.py."""

import math
import os
import signal
import time
import xml.etree.ElementTree as ET

import dbus
import pytest

from accelcal_bus import (ERROR, SENSOR, WIZARD, Accelcald, Client, call_as_nobody,
                          dbus_error_name, reload_refused, wait_until)


def test_ready_only_once_bus_device_and_socket_are_up(daemon, client):
    assert daemon.notify.has("READY", "1")
    assert client.sensor_property("State") == "streaming"
    assert os.path.exists(daemon.socket)
    assert any("STATUS" in m and "Streaming" in m["STATUS"] for m in daemon.notify.poll())


def test_sensor_properties_describe_the_emulated_device(client, daemon, truth):
    assert client.sensor_property("Device") == "mpu6050"
    assert client.sensor_property("Uri") == "local:"
    assert client.sensor_property("SampleRate") == pytest.approx(50)
    assert client.sensor_property("Scale") == pytest.approx(truth["scale"])
    assert client.sensor_property("ReadingsSocket") == daemon.socket


def test_missing_store_means_identity_and_says_so(client, daemon):
    assert not os.path.exists(daemon.calibration)
    assert client.sensor_property("Calibrated") is False
    assert client.sensor_property("Matrix") == [1, 0, 0, 0, 1, 0, 0, 0, 1]
    assert client.sensor_property("Offset") == [0, 0, 0]
    assert client.sensor_property("CalibratedAt") == 0
    assert client.sensor_property("CalibrationError") == ""
    assert "uncalibrated" in daemon.log_text()
    # Nothing configured: a session without g uses the standard value, and says so.
    assert client.sensor_property("ConfiguredGravity") == 9.80665
    assert client.sensor_property("GravitySource") == "standard"


def test_get_reading_follows_the_board(client, emu, truth):
    g = truth["gravity"]
    for direction in ([0, 0, 1], [1, 0, 0], [0, -1, 0]):
        mark = emu.orient(*direction)

        def in_new_pose():
            corrected, raw, t = client.sensor.GetReading()
            return t >= mark["t_ns"] and (corrected, raw, t)

        corrected, raw, t = wait_until(in_new_pose, "a reading in the new pose")
        # Uncalibrated: corrected is the raw reading, and the dominant axis
        # is the one that points up (offsets are far below g).
        assert list(corrected) == list(raw)
        axis = max(range(3), key=lambda i: abs(raw[i]))
        assert direction[axis] != 0
        assert math.copysign(1, raw[axis]) == direction[axis]
        assert math.sqrt(sum(float(v) ** 2 for v in raw)) == pytest.approx(g, abs=1.0)


def interfaces(root):
    """{interface: {("method"|"signal"|"property", name): details}} for ours."""
    out = {}
    for iface in root.iter("interface"):
        name = iface.get("name")
        if not name.startswith("io.accelcal."):
            continue
        members = {}
        for m in iface:
            if m.tag in ("method", "signal"):
                members[(m.tag, m.get("name"))] = [
                    (a.get("name"), a.get("type"),
                     a.get("direction", "in" if m.tag == "method" else "out"))
                    for a in m.iter("arg")]
            elif m.tag == "property":
                emits = [a.get("value") for a in m.iter("annotation")
                         if a.get("name") == "org.freedesktop.DBus.Property.EmitsChangedSignal"]
                members[(m.tag, m.get("name"))] = (m.get("type"), m.get("access"),
                                                   emits[0] if emits else "true")
        out[name] = members
    return out


def test_temperature_follows_the_die_without_a_signal_per_sample(client, emu, truth):
    """Sensor.Temperature is the emulated die's, from the buffer; a 5 degC
    ramp over 3 s is announced in steps of >= 0.1 degC at most once a second,
    not at 50 Hz; CalibrationTemperature is NaN while uncalibrated."""
    ambient = truth["thermal"]["ambient_c"]
    assert math.isnan(client.sensor_property("CalibrationTemperature"))
    wait_until(lambda: abs(client.sensor_property("Temperature") - emu.temperature()["die_c"])
               < 0.2, "Temperature to read the die")
    client.changes.clear()
    try:
        emu.temperature("ramp", ambient + 5, 3)
        started = time.monotonic()
        wait_until(lambda: client.sensor_property("Temperature") > ambient + 4.8,
                   "Temperature to follow the ramp")
        wait_until(lambda: any(c.get("Temperature", 0) > ambient + 4.8 for _, c in client.changes),
                   "PropertiesChanged(Temperature) at the top of the ramp")
        elapsed = time.monotonic() - started
        announced = [c["Temperature"] for s, c in client.changes
                     if s == SENSOR and "Temperature" in c]
        assert 2 <= len(announced) <= elapsed + 2, announced
        steps = [b - a for a, b in zip(announced, announced[1:])]
        assert all(step >= 0.1 for step in steps), announced
    finally:
        emu.temperature("set", ambient)


def test_introspection_matches_the_reference_xml(client):
    live = client.object.Introspect(dbus_interface="org.freedesktop.DBus.Introspectable")
    with open(os.environ["ACCELCAL_INTROSPECTION_XML"]) as f:
        reference = ET.fromstring(f.read())
    got, want = interfaces(ET.fromstring(str(live))), interfaces(reference)
    assert set(got) == {SENSOR, WIZARD}
    assert got == want


@pytest.mark.parametrize("options, option", [
    ({"poses": dbus.String("nine")}, "poses"),
    ({"poses": dbus.UInt32(7)}, "poses"),
    ({"seconds": dbus.Double(0)}, "seconds"),
    ({"seconds": dbus.String("3")}, "seconds"),
    ({"g": dbus.Double(1.62)}, "g"),
    ({"latitude": dbus.Double(123.0)}, "latitude"),
    ({"auto": dbus.UInt32(1)}, "auto"),
    ({"colour": dbus.String("red")}, "colour"),
])
def test_start_names_the_bad_option(client, options, option):
    with pytest.raises(dbus.DBusException) as e:
        client.start(**options)
    assert dbus_error_name(e) == ERROR + "InvalidArgs"
    assert "'%s'" % option in e.value.get_dbus_message()
    assert client.wizard_property("State") == "idle"


def test_capture_checks_its_arguments(client):
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.Capture(dbus.UInt32(1))
    assert dbus_error_name(e) == ERROR + "InvalidState"
    client.start(poses=dbus.UInt32(9), auto=dbus.Boolean(False))
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.Capture(dbus.UInt32(10))
    assert dbus_error_name(e) == ERROR + "InvalidArgs"
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.get_dbus_method("Capture")("one", signature="s")
    assert dbus_error_name(e) == "org.freedesktop.DBus.Error.InvalidArgs"
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.Fit()
    assert dbus_error_name(e) == ERROR + "InvalidState"
    with pytest.raises(dbus.DBusException) as e:
        client.wizard.DescribePose(dbus.UInt32(0))
    assert dbus_error_name(e) == ERROR + "InvalidArgs"
    client.wizard.Cancel()


def test_describe_pose_gives_the_design(client):
    labels = set()
    for pose in range(1, 10):
        label, instruction, direction = client.wizard.DescribePose(dbus.UInt32(pose))
        assert label and instruction
        assert math.sqrt(sum(float(v) ** 2 for v in direction)) == pytest.approx(1.0)
        labels.add(str(label))
    assert len(labels) == 9


def test_a_second_client_is_refused_while_one_owns_the_wizard(client, bus):
    client.start(poses=dbus.UInt32(12), auto=dbus.Boolean(False))
    assert client.wizard_property("Owner") == client.unique_name()
    assert client.wizard_property("PoseCount") == 12
    other = Client(bus.address)
    try:
        for call in (lambda: other.start(), lambda: other.wizard.Capture(dbus.UInt32(1)),
                     lambda: other.wizard.Cancel(), lambda: other.wizard.Fit()):
            with pytest.raises(dbus.DBusException) as e:
                call()
            assert dbus_error_name(e) == ERROR + "Busy"
            assert client.unique_name() in e.value.get_dbus_message()
        # Reading stays open to everyone.
        assert other.wizard_property("State") == "waiting"
        other.sensor.GetReading()
    finally:
        other.close()
    client.wizard.Cancel()
    assert client.wizard_property("State") == "idle"
    assert client.wizard_property("Owner") == ""


def test_the_owner_leaving_cancels_the_session(daemon, bus):
    owner = Client(bus.address)
    watcher = Client(bus.address)
    try:
        owner.start(auto=dbus.Boolean(False))
        name = owner.unique_name()
        assert watcher.wizard_property("Owner") == name
        owner.close()
        wait_until(lambda: watcher.wizard_property("State") == "idle", "the session to end")
        assert watcher.wizard_property("Owner") == ""
        # ... and the wizard is free for the next caller.
        watcher.start(auto=dbus.Boolean(False))
        assert watcher.wizard_property("Owner") == watcher.unique_name()
        watcher.wizard.Cancel()
    finally:
        watcher.close()
    assert name in daemon.log_text()


@pytest.mark.parametrize("interface, method, signature, args", [
    (WIZARD, "Start", "a{sv}", ({},)),
    (WIZARD, "Save", "", ()),
    (SENSOR, "Reset", "", ()),
    (SENSOR, "SetThermalDrift", "dddadad", (25.0, 20.0, 40.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])),
    (SENSOR, "SetGyroThermalDrift", "dddadad",
     (25.0, 20.0, 40.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])),
    (SENSOR, "Restore", "s", ("0123456789abcdef",)),
])
def test_an_unprivileged_caller_cannot_change_the_calibration(bus, daemon, client, interface,
                                                              method, signature, args):
    name, message = call_as_nobody(bus.address, interface, method, signature, *args)
    assert name == ERROR + "NotAuthorized", message
    assert "io.accelcal.calibrate" in message
    assert client.wizard_property("State") == "idle"
    assert daemon.alive()


def test_an_unprivileged_caller_can_read(bus, daemon):
    name, message = call_as_nobody(bus.address, SENSOR, "GetReading")
    assert name == "", message
    name, message = call_as_nobody(bus.address, WIZARD, "DescribePose", "u", 1)
    assert name == "", message
    name, message = call_as_nobody(bus.address, SENSOR, "ListHistory")
    assert name == "", message


def test_device_loss_is_reported_and_survived(client, emu, daemon):
    emu.unplug()
    wait_until(lambda: client.sensor_property("State") == "no-device", "state no-device")
    with pytest.raises(dbus.DBusException) as e:
        client.sensor.GetReading()
    assert dbus_error_name(e) == ERROR + "NoDevice"
    with pytest.raises(dbus.DBusException) as e:
        client.start()
    assert dbus_error_name(e) == ERROR + "NoDevice"
    emu.plug()
    wait_until(lambda: client.sensor_property("State") == "streaming", "the device to return")

    def reading():
        try:
            return client.sensor.GetReading()
        except dbus.DBusException as e:
            assert e.get_dbus_name() == ERROR + "NoDevice"  # no sample yet
            return None

    wait_until(reading, "a reading from the returned device")
    assert any(s == "io.accelcal.Calibrator1.Sensor" and c.get("State") == "no-device"
               for s, c in client.changes)
    assert daemon.alive()


def test_a_bad_store_is_reported_and_left_alone(bus, workdir):
    d = Accelcald(bus, os.path.join(workdir, "bad-store"))
    os.makedirs(os.path.dirname(d.calibration), exist_ok=True)
    garbage = "[calibration]\nformat = accelcal-calibration/1\nS.row0 = nan 0 0\n"
    with open(d.calibration, "w") as f:
        f.write(garbage)
    # The module's daemon owns the name; this one would queue behind it.
    # Give it a bus of its own.
    from accelcal_bus import PrivateBus
    with PrivateBus(d.directory) as own_bus:
        d.bus = own_bus
        with d:
            c = Client(own_bus.address)
            assert c.sensor_property("Calibrated") is False
            error = c.sensor_property("CalibrationError")
            assert d.calibration in error
            assert c.sensor_property("Matrix") == [1, 0, 0, 0, 1, 0, 0, 0, 1]
            c.close()
            assert d.alive()
    with open(d.calibration) as f:
        assert f.read() == garbage


def test_sighup_with_a_broken_config_keeps_the_running_one(daemon, client):
    with open(daemon.config) as f:
        good = f.read()
    try:
        reload_refused(daemon, "[accelcald]\nrate = fast\n")
        assert daemon.alive()
        assert client.sensor_property("State") == "streaming"
        assert client.sensor_property("SampleRate") == pytest.approx(50)
    finally:
        with open(daemon.config, "w") as f:
            f.write(good)


def own_daemon(workdir, name, **kwargs):
    """A second accelcald needs a bus of its own (the module's owns the name)."""
    from accelcal_bus import PrivateBus
    directory = os.path.join(workdir, name)
    os.makedirs(directory, exist_ok=True)
    bus = PrivateBus(directory).__enter__()
    return bus, Accelcald(bus, directory, **kwargs)


def test_flags_win_over_the_config_file(workdir):
    bus, d = own_daemon(workdir, "config", config_text="[accelcald]\nrate = 100\ngravity = 9.79\n")
    try:
        with d:
            c = Client(bus.address)
            # --rate 50 on the command line wins; gravity comes from the file.
            assert c.sensor_property("SampleRate") == pytest.approx(50)
            assert c.sensor_property("Gravity") == pytest.approx(9.79)
            # What a session without g uses, and where it comes from.
            assert c.sensor_property("ConfiguredGravity") == pytest.approx(9.79)
            assert c.sensor_property("GravitySource") == "value"
            c.close()
    finally:
        bus.__exit__()


def test_a_configured_location_is_the_gravity_source(workdir):
    bus, d = own_daemon(workdir, "location",
                        config_text="[accelcald]\nlatitude = 45\naltitude = 100\n")
    try:
        with d:
            c = Client(bus.address)
            # WGS-84 normal gravity at 45 degrees, less 0.3086 mGal/m x 100 m.
            assert c.sensor_property("ConfiguredGravity") == pytest.approx(9.80589, abs=2e-5)
            assert c.sensor_property("GravitySource") == "location"
            c.close()
    finally:
        bus.__exit__()


def test_a_bad_flag_or_config_stops_the_start_with_a_reason(workdir):
    import subprocess
    from accelcal_bus import accelcald_path
    out = subprocess.run([accelcald_path(), "--config", "/nonexistent/accelcald.conf"],
                         capture_output=True, text=True, timeout=30)
    assert out.returncode != 0
    assert "/nonexistent/accelcald.conf" in out.stderr
    empty = os.path.join(workdir, "empty.conf")
    open(empty, "w").close()
    out = subprocess.run([accelcald_path(), "--config", empty, "--rate", "fast"],
                         capture_output=True, text=True, timeout=30)
    assert out.returncode != 0
    assert "--rate" in out.stderr and "fast" in out.stderr


def test_watchdog_and_clean_shutdown(workdir):
    bus, d = own_daemon(workdir, "watchdog", env={"WATCHDOG_USEC": "200000"})
    try:
        d.start()
        wait_until(lambda: d.notify.has("WATCHDOG", "1"), "a WATCHDOG=1 ping")
        assert d.stop(signal.SIGTERM) == 0
        assert any(m.get("STOPPING") == "1" for m in d.stopped_messages)
        assert "accelcald stopping" in d.log_text()
    finally:
        bus.__exit__()
