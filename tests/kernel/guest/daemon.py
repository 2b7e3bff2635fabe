# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald and its clients in the kernel rig's guest: a private
dbus-daemon, the host-built accelcald on the real driver, busctl for D-Bus
calls (no Python bindings: they take seconds to import under emulation) and
a plain socket client for the readings."""
import json
import os
import queue
import socket
import subprocess
import threading
import time
from pathlib import Path

from chip import wait_for

BUS_NAME = "io.accelcal.Calibrator1"
OBJECT_PATH = "/io/accelcal/Calibrator1"
SENSOR = "io.accelcal.Calibrator1.Sensor"
WIZARD = "io.accelcal.Calibrator1.Wizard"
RUNTIME = Path("/tmp/accelcal")  # the guest's own tmpfs
BUILD_DIR = Path(os.environ.get("ACCELCAL_BUILD_DIR", "."))
SOURCE_DIR = Path(os.environ.get("ACCELCAL_SOURCE_DIR", "."))
# The build's programs; ACCELCAL_ACCELCALD / ACCELCAL_CALIB_WIZARD override
# them when trying other builds by hand.
ACCELCALD = Path(os.environ.get("ACCELCAL_ACCELCALD", BUILD_DIR / "daemon" / "service" / "accelcald"))
CALIB_WIZARD = Path(os.environ.get("ACCELCAL_CALIB_WIZARD",
                                   BUILD_DIR / "tools" / "calib_wizard" / "calib-wizard"))


BUS_CONFIG = """<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>accelcal-kernel-rig</type>
  <listen>{address}</listen>
  <auth>EXTERNAL</auth>
  <policy context="default">
    <allow user="*"/>
    <allow own="*"/>
    <allow send_destination="*"/>
    <allow receive_sender="*"/>
  </policy>
</busconfig>
"""


class PrivateBus:
    """A dbus-daemon of its own, open to all: everything here runs as root."""

    def __init__(self):
        RUNTIME.mkdir(parents=True, exist_ok=True)
        self.address = f"unix:path={RUNTIME / 'bus.sock'}"
        config = RUNTIME / "bus.conf"
        config.write_text(BUS_CONFIG.format(address=self.address))
        self.process = subprocess.Popen(
            ["dbus-daemon", "--nofork", "--nosyslog", f"--config-file={config}", "--print-address=1"],
            stdout=subprocess.PIPE, text=True)
        if not self.process.stdout.readline().strip():
            raise RuntimeError("Failed to start dbus-daemon")

    def close(self):
        self.process.kill()
        self.process.wait()


class Daemon:
    """One accelcald process; its stderr (the log) goes to a file."""

    runs = 0

    def __init__(self, bus: PrivateBus, *flags: str):
        Daemon.runs += 1
        self.bus = bus
        self.socket = RUNTIME / "readings.sock"
        self.calibration = RUNTIME / "calibration.conf"
        self.log = RUNTIME / f"accelcald-{Daemon.runs}.log"
        config = RUNTIME / "accelcald.conf"
        config.write_text("")  # never the host's /etc/accelcal
        with open(self.log, "w") as log:
            self.process = subprocess.Popen(
                [str(ACCELCALD), "--config", str(config), "--bus", bus.address,
                 "--socket", str(self.socket), "--calibration", str(self.calibration),
                 "--gravity", "9.80665", "--idle-timeout", "0", *flags],
                stdout=log, stderr=subprocess.STDOUT)
        self.wait(lambda: self.owns_name(), "accelcald on the bus")

    def owns_name(self) -> bool:
        if self.process.poll() is not None:
            raise RuntimeError(f"accelcald exited with {self.process.returncode}:\n{self.log_text()}")
        return self.busctl("get-property", BUS_NAME, OBJECT_PATH, SENSOR, "State", check=False).returncode == 0

    def log_text(self) -> str:
        return self.log.read_text(errors="replace")

    def wait(self, predicate, what: str, deadline_s: float = 30.0):
        try:
            return wait_for(predicate, what, deadline_s)
        except TimeoutError as e:
            raise TimeoutError(f"{e}; accelcald log:\n{self.log_text()}") from None

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()

    # D-Bus through busctl ----------------------------------------------------
    def busctl(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        proc = subprocess.run(["busctl", f"--address={self.bus.address}", "--json=short", *args],
                              capture_output=True, text=True)
        if check and proc.returncode:
            raise RuntimeError(f"Failed to run busctl {' '.join(args)}: {proc.stderr.strip()}")
        return proc

    def get(self, interface: str, name: str):
        out = self.busctl("get-property", BUS_NAME, OBJECT_PATH, interface, name).stdout
        return json.loads(out)["data"]

    def call(self, interface: str, method: str, signature: str = "", *args):
        out = self.busctl("call", BUS_NAME, OBJECT_PATH, interface, method,
                          *([signature, *map(str, args)] if signature else [])).stdout
        return json.loads(out)["data"] if out.strip() else None

    def state(self) -> str:
        return self.get(SENSOR, "State")

    def wait_state(self, state: str, deadline_s: float = 30.0):
        return self.wait(lambda: self.state() == state, f"Sensor.State {state}", deadline_s)


class PropertyWatch:
    """Property changes of one interface as they happen, from busctl monitor:
    one process for the whole watch, not one busctl per poll."""

    def __init__(self, bus: PrivateBus, interface: str):
        self.interface = interface
        self.changes = queue.Queue()
        self.process = subprocess.Popen(
            ["busctl", f"--address={bus.address}", "--json=short", "monitor",
             f"--match=type='signal',path='{OBJECT_PATH}',member='PropertiesChanged'"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            try:
                message = json.loads(line)
                interface, changed, _ = message["payload"]["data"]
            except (ValueError, KeyError, TypeError):
                continue
            if interface == self.interface:
                for name, value in changed.items():
                    self.changes.put((name, value["data"]))

    def get(self, timeout: float):
        """(name, value) of the next change, or None after timeout seconds."""
        try:
            return self.changes.get(timeout=timeout)
        except queue.Empty:
            return None

    def close(self):
        self.process.kill()
        self.process.wait()


class Readings:
    """A client of the readings socket (newline-delimited JSON)."""

    def __init__(self, path: Path, command: dict = None):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(20)
        self.sock.connect(str(path))
        self.file = self.sock.makefile("r")
        self.hello = self.next("HELLO")
        if command:
            self.sock.sendall((json.dumps(command) + "\n").encode())

    def next(self, wanted: str = None) -> dict:
        while True:
            line = self.file.readline()
            if not line:
                raise EOFError("the daemon closed the readings socket")
            message = json.loads(line)
            if wanted is None or message["class"] == wanted:
                return message

    def accel(self, count: int) -> list:
        return [self.next("ACCEL") for _ in range(count)]

    def mean(self, count: int, key: str = "") -> list:
        readings = self.accel(count)
        return [sum(r[key + axis] for r in readings) / count for axis in "xyz"]

    def close(self):
        self.file.close()
        self.sock.close()


def run_wizard(bus: PrivateBus, *args: str) -> subprocess.Popen:
    """calib-wizard in the background; its messages (stderr) go to a file so
    that a chatty run never blocks on a full pipe: see wizard_messages()."""
    with open(RUNTIME / "calib-wizard.log", "w") as messages:
        return subprocess.Popen([str(CALIB_WIZARD), "--bus", bus.address, *args],
                                stdout=subprocess.PIPE, stderr=messages, text=True)


def wizard_messages() -> str:
    return (RUNTIME / "calib-wizard.log").read_text(errors="replace")


def settle(seconds: float):
    """Give the daemon's pipeline time to carry a change of the chip's input."""
    time.sleep(seconds)
