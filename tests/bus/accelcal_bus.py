# SPDX-License-Identifier: LGPL-2.1-or-later
"""Test harness: a private dbus-daemon and accelcald on the emulated MPU6050.

    with PrivateBus(tmp) as bus, Accelcald(bus, tmp) as daemon:
        client = Client(bus.address)
        client.sensor_property("State")

Everything is real: dbus-daemon, accelcald, libiio on the emulated device
(the tests run under tests/emulator/emulated-mpu6050), python3-dbus as the
client.  Waits are bounded so that a broken daemon fails a test rather than
hanging it; nothing asserts on how long anything took.
"""

import json
import os
import signal
import subprocess
import sys
import time

import dbus
import dbus.mainloop.glib
from gi.repository import GLib

sys.path.insert(0, os.environ.get("ACCELCAL_EMULATOR_DIR",
                                  os.path.join(os.path.dirname(__file__), "..", "emulator")))
from emu_client import EmuClient  # noqa: E402,F401

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "support"))
from reachable import reachable  # noqa: E402
from readings_socket import Readings  # noqa: E402,F401
from sd_notify import NotifySocket  # noqa: E402,F401

dbus.mainloop.glib.DBusGMainLoop(set_as_default=True)

BUS_NAME = "io.accelcal.Calibrator1"
OBJECT_PATH = "/io/accelcal/Calibrator1"
SENSOR = "io.accelcal.Calibrator1.Sensor"
WIZARD = "io.accelcal.Calibrator1.Wizard"
ERROR = "io.accelcal.Calibrator1.Error."
HERE = os.path.dirname(os.path.abspath(__file__))
NOBODY = 65534
# Upper bound on any wait: generous, only there so that a hang fails.
PATIENCE = 60.0


def accelcald_path():
    return os.environ["ACCELCALD"]


def wait_until(predicate, what, timeout=PATIENCE):
    """Runs the GLib loop (signals arrive) until predicate() is true."""
    context = GLib.MainContext.default()
    deadline = time.monotonic() + timeout
    while True:
        while context.pending():
            context.iteration(False)
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError("gave up waiting for " + what)
        context.iteration(False)
        time.sleep(0.01)


class PrivateBus:
    """dbus-daemon with tests/bus/test-bus.conf on a socket in `directory`."""

    def __init__(self, directory):
        self.directory = directory
        self.path = os.path.join(directory, "bus.sock")
        self.address = "unix:path=" + self.path
        self.process = None

    def __enter__(self):
        # Reachable by 'nobody' for the authorization tests.
        os.chmod(self.directory, 0o755)
        self.process = subprocess.Popen(
            ["dbus-daemon", "--nofork", "--nosyslog", "--config-file=" + os.path.join(HERE, "test-bus.conf"),
             "--address=" + self.address, "--print-address=1"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        line = self.process.stdout.readline().decode().strip()
        if not line:
            raise RuntimeError("dbus-daemon did not start: " + self.process.stderr.read().decode())
        os.chmod(self.path, 0o777)
        return self

    def __exit__(self, *exc):
        self.process.terminate()
        self.process.wait(timeout=10)


class Accelcald:
    """accelcald on the private bus, its socket and store in `directory`."""

    def __init__(self, bus, directory, extra=(), config_text="", wait_ready=True, env=None):
        self.bus = bus
        self.directory = directory
        self.calibration = os.path.join(directory, "store", "calibration.conf")
        self.socket = os.path.join(directory, "readings.sock")
        self.config = os.path.join(directory, "accelcald.conf")
        self.extra = list(extra)
        self.config_text = config_text
        self.wait_ready = wait_ready
        self.env = env or {}
        self.process = None
        self.notify = None
        self.log_path = os.path.join(directory, "accelcald.log")

    def start(self):
        os.makedirs(os.path.dirname(self.calibration), exist_ok=True)
        if not os.path.exists(self.config):
            with open(self.config, "w") as f:
                f.write(self.config_text)
        if self.notify is None:
            self.notify = NotifySocket(self.directory)
        env = dict(os.environ, NOTIFY_SOCKET=self.notify.path, **self.env)
        self.log = open(self.log_path, "ab")
        self.process = subprocess.Popen(
            [accelcald_path(), "--config", self.config, "--bus", self.bus.address,
             "--socket", self.socket, "--calibration", self.calibration, "--rate", "50",
             "--log-level", "debug"] + self.extra + self.never_idle(),
            env=env, stdout=self.log, stderr=self.log)
        if self.wait_ready:
            wait_until(lambda: self.notify.has("READY", "1") or self.process.poll() is not None,
                       "READY=1 from accelcald")
            assert self.process.poll() is None, "accelcald exited: " + self.log_text()
        return self

    def never_idle(self):
        # These tests watch a daemon that streams between their calls; the
        # idle tests give their own --idle-timeout.
        return [] if "--idle-timeout" in self.extra else ["--idle-timeout", "0"]

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    def stop(self, sig=signal.SIGTERM):
        if self.process and self.process.poll() is None:
            self.process.send_signal(sig)
            self.process.wait(timeout=20)
        rc = self.process.returncode if self.process else None
        self.process = None
        if self.notify:
            self.notify.close()
            self.stopped_messages = self.notify.poll()
            os.unlink(self.notify.path)
            self.notify = None
        return rc

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def log_text(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode(errors="replace")


class Client:
    """One bus connection: a separate peer with its own unique name."""

    def __init__(self, address):
        self.connection = dbus.bus.BusConnection(address)
        self.object = self.connection.get_object(BUS_NAME, OBJECT_PATH, introspect=False)
        self.sensor = dbus.Interface(self.object, SENSOR)
        self.wizard = dbus.Interface(self.object, WIZARD)
        self.properties = dbus.Interface(self.object, dbus.PROPERTIES_IFACE)
        self.signals = []
        self.changes = []
        self.connection.add_signal_receiver(
            self._on_signal, dbus_interface=WIZARD, bus_name=BUS_NAME, member_keyword="member")
        self.connection.add_signal_receiver(
            self._on_changed, signal_name="PropertiesChanged",
            dbus_interface=dbus.PROPERTIES_IFACE, bus_name=BUS_NAME, path=OBJECT_PATH)

    def _on_signal(self, *args, member=None):
        self.signals.append((str(member), [python(a) for a in args]))

    def _on_changed(self, interface, changed, invalidated):
        self.changes.append((str(interface), {str(k): python(v) for k, v in changed.items()}))

    def close(self):
        self.connection.close()

    def unique_name(self):
        return str(self.connection.get_unique_name())

    def sensor_property(self, name):
        return python(self.properties.Get(SENSOR, name))

    def wizard_property(self, name):
        return python(self.properties.Get(WIZARD, name))

    def signals_named(self, member):
        return [args for m, args in self.signals if m == member]

    def start(self, **options):
        self.wizard.Start(dbus.Dictionary(options, signature="sv"))


def python(value):
    """dbus types to plain Python ones."""
    if isinstance(value, dbus.Boolean):
        return bool(value)
    if isinstance(value, (dbus.Int16, dbus.Int32, dbus.Int64, dbus.UInt16, dbus.UInt32,
                          dbus.UInt64, dbus.Byte)):
        return int(value)
    if isinstance(value, dbus.Double):
        return float(value)
    if isinstance(value, (dbus.String, dbus.ObjectPath, dbus.Signature)):
        return str(value)
    if isinstance(value, (dbus.Array, list)):
        return [python(v) for v in value]
    if isinstance(value, (dbus.Struct, tuple)):
        return tuple(python(v) for v in value)
    if isinstance(value, (dbus.Dictionary, dict)):
        return {python(k): python(v) for k, v in value.items()}
    return value


def dbus_error_name(excinfo):
    return excinfo.value.get_dbus_name()


def call_as(uid, address, steps):
    """Runs `steps` (see call_as.py) on one connection of a process with
    uid and gid `uid`; returns [{"name": unique name}, result per step]."""
    out = subprocess.run(
        ["setpriv", "--reuid=%d" % uid, "--regid=%d" % uid, "--clear-groups",
         sys.executable, reachable(os.path.join(HERE, "call_as.py")), address,
         json.dumps(steps)],
        capture_output=True, text=True, timeout=PATIENCE)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def call_as_nobody(address, interface, method, signature="", *args):
    """One call as uid 65534; returns (D-Bus error name or "", message)."""
    result = call_as(NOBODY, address, [[interface, method, signature, list(args)]])[1]
    return result.get("error", ""), result.get("message", "")


def read_store(path):
    """S (3x3) and O from a calibration file (accelcal-calibration/1)."""
    values = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if "=" in line and not line.startswith(("#", ";", "[")):
                key, value = (p.strip() for p in line.split("=", 1))
                values[key] = value
    S = [[float(v) for v in values["S.row%d" % i].split()] for i in range(3)]
    O = [float(v) for v in values["O"].split()]
    return S, O, values


def capture_and_wait(client, pose):
    """Asks the wizard to capture `pose` and waits for the PoseCaptured or
    PoseRejected it answers with; returns ("captured", None) or
    ("rejected", the rejection's arguments)."""
    captured = len(client.signals_named("PoseCaptured"))
    rejected = len(client.signals_named("PoseRejected"))
    client.wizard.Capture(dbus.UInt32(pose))
    wait_until(lambda: len(client.signals_named("PoseCaptured")) > captured or
               len(client.signals_named("PoseRejected")) > rejected,
               "pose %d to be captured or rejected" % pose)
    if len(client.signals_named("PoseRejected")) > rejected:
        return "rejected", client.signals_named("PoseRejected")[-1]
    assert client.signals_named("PoseCaptured")[-1] == [pose]
    return "captured", None


SETTLE = 0.3  # s: lets samples of the previous orientation drain from the pipeline


def hold(emu, direction):
    emu.still()
    emu.orient(*direction)
    time.sleep(SETTLE)


def served_gyro(daemon, count=40):
    """The mean gx, gy, gz a readings client of `daemon` gets, rad/s."""
    r = Readings(daemon.socket)
    try:
        r.send({"cmd": "watch", "gyro": True})
        assert r.line_of("WATCH")["gyro"] is True
        rows = [r.line_of("ACCEL") for _ in range(count + 5)][5:]
    finally:
        r.close()
    return [sum(row[k] for row in rows) / len(rows) for k in ("gx", "gy", "gz")]


def reload_config(daemon, text):
    """`daemon`'s accelcald.conf becomes `text`, read again on SIGHUP."""
    with open(daemon.config, "w") as f:
        f.write(text)
    before = daemon.log_text().count("Configuration reloaded")
    daemon.process.send_signal(signal.SIGHUP)
    wait_until(lambda: daemon.log_text().count("Configuration reloaded") > before, "the reload")


def capture(client, emu, pose, direction=None):
    """Holds the board in `pose` (or `direction`) and captures it; returns
    ("captured", None) or ("rejected", reason)."""
    if direction is None:
        direction = [float(v) for v in client.wizard.DescribePose(dbus.UInt32(pose))[2]]
    hold(emu, direction)
    return capture_and_wait(client, pose)


def run_poses(client, emu, truth, poses=9, seconds=1.0):
    """A whole run of the wizard, the board held in each pose it asks for;
    ends in review."""
    client.start(poses=dbus.UInt32(poses), seconds=dbus.Double(seconds),
                 g=dbus.Double(truth["gravity"]), auto=dbus.Boolean(False))
    for pose in range(1, poses + 1):
        assert client.wizard_property("Pose") == pose
        outcome, reason = capture(client, emu, pose)
        assert outcome == "captured", reason
    assert client.wizard_property("State") == "review"


def reload_refused(daemon, config_text):
    """Writes `config_text` as the daemon's config, sends SIGHUP and waits
    for the daemon to log that it keeps the running configuration."""
    with open(daemon.config, "w") as f:
        f.write(config_text)
    before = daemon.log_text().count("keeping the running one")
    daemon.process.send_signal(signal.SIGHUP)
    wait_until(lambda: daemon.log_text().count("keeping the running one") > before,
               "the reload to be refused")


def restart_calibrated(daemon, address, matrix=None, offset=None):
    """Restarts the daemon and checks that it loaded its store as a valid
    calibration (and, when given, that it applies `matrix` and `offset`)."""
    daemon.stop()
    daemon.start()
    c = Client(address)
    try:
        assert c.sensor_property("Calibrated") is True
        assert c.sensor_property("CalibrationError") == ""
        if matrix is not None:
            assert c.sensor_property("Matrix") == matrix
        if offset is not None:
            assert c.sensor_property("Offset") == offset
    finally:
        c.close()
