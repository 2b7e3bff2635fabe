# SPDX-License-Identifier: LGPL-2.1-or-later
"""A private D-Bus daemon and accelcald on the emulated MPU6050, for tests.

Runs under tests/emulator/emulated-mpu6050 (real libiio sees the emulated
device); the bus is the tests' own dbus-daemon with its own configuration,
never the host's system bus.
"""

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

WIZARD = os.environ.get("CALIB_WIZARD", "calib-wizard")
ACCELCALD = os.environ.get("ACCELCALD", "accelcald")
HERE = os.path.dirname(os.path.realpath(__file__))
EMUCTL = os.path.join(HERE, "..", "emulator", "emuctl")

BUS_CONFIG = os.path.join(HERE, "private-bus.conf")
PLAYER = os.path.join(HERE, "play_person.py")


def wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise TimeoutError("timed out waiting for " + what)


class PrivateBus:
    def __init__(self, directory):
        os.chmod(directory, 0o755)  # other users' clients may connect too
        self.path = os.path.join(directory, "bus")
        self.address = "unix:path=" + self.path
        self.log = open(os.path.join(directory, "dbus.log"), "w", encoding="utf-8")
        # Up once it prints its address, which it does after listen(): the
        # socket file appears at bind(), and a daemon connecting in between
        # is refused.
        self.process = subprocess.Popen(["dbus-daemon", "--config-file=" + BUS_CONFIG,
                                         "--address=" + self.address, "--nofork", "--nopidfile",
                                         "--print-address=1"],
                                        stdout=subprocess.PIPE, stderr=self.log)
        if not self.process.stdout.readline().strip():
            raise RuntimeError("dbus-daemon did not start: see " + self.log.name)
        self.process.stdout.close()

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=10)
        self.log.close()


class Daemon:
    """accelcald with a temporary calibration file and socket, READY=1 awaited."""

    def __init__(self, directory, bus, gravity):
        self.directory = directory
        self.socket_path = os.path.join(directory, "readings.sock")
        self.calibration = os.path.join(directory, "calibration.conf")
        self.config = os.path.join(directory, "accelcald.conf")
        self.log_path = os.path.join(directory, "accelcald.log")
        open(self.config, "w").close()
        self.bus = bus
        self.gravity = gravity
        self.process = None
        self.extra_args = []  # more of accelcald's flags, for tests that need them
        self.start()

    def start(self):
        notify = os.path.join(self.directory, "notify")
        if os.path.exists(notify):
            os.unlink(notify)
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        listener.bind(notify)
        listener.settimeout(30)
        env = dict(os.environ, NOTIFY_SOCKET=notify)
        self.log = open(self.log_path, "a", encoding="utf-8")
        self.process = subprocess.Popen(
            [ACCELCALD, "--config", self.config, "--bus", self.bus.address, "--socket",
             self.socket_path, "--calibration", self.calibration, "--rate", "50",
             "--idle-timeout", "0"] + self.extra_args +
            # gravity None: none configured (the standard value, and run asks).
            ([] if self.gravity is None else ["--gravity", repr(self.gravity)]),
            env=env, stderr=self.log)
        try:
            while True:
                message = listener.recv(4096).decode()
                if "READY=1" in message.split("\n"):
                    break
        except socket.timeout:
            self.stop()
            raise RuntimeError("accelcald did not become ready: " + self.read_log())
        finally:
            listener.close()

    def read_log(self):
        with open(self.log_path, encoding="utf-8") as f:
            return f.read()

    def stop(self):
        if self.process and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            self.process.wait(timeout=20)
        self.log.close()


@contextlib.contextmanager
def daemon_without_gravity(daemon):
    """The daemon restarted with no local g configured, then as it was."""
    gravity = daemon.gravity
    daemon.stop()
    daemon.gravity = None
    daemon.start()
    try:
        yield daemon
    finally:
        daemon.stop()
        daemon.gravity = gravity
        daemon.start()


def truth():
    with open(os.environ["ACCELCAL_EMU_TRUTH"], encoding="utf-8") as f:
        return json.load(f)


def emuctl(*args):
    subprocess.run([EMUCTL, *[str(a) for a in args]], check=True, capture_output=True,
                   timeout=10)


def wizard(bus, *args, timeout=300, user=None, **kwargs):
    cmd = [WIZARD, "--bus", bus.address, *args]
    if user:
        cmd = ["setpriv", "--reuid", str(user), "--regid", str(user), "--clear-groups"] + cmd
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kwargs)


def play(bus, *args, fidget=0, answer=None, stdout=None):
    """calib-wizard run ARGS while play_person.py turns the board into each
    pose asked for (moving it during pose `fidget`'s first capture)."""
    cmd = [sys.executable, PLAYER, "--fidget", str(fidget)] + \
        (["--stdout", stdout] if stdout else []) + ["--", WIZARD, "--bus", bus.address, "run",
                                                     *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=400, input=answer)


def calibrate(bus, truth, *args, daemon=None):
    """A whole calibration through the wizard (run --yes ARGS, one second a
    pose, the emulator's g); asserts it succeeded and returns the run."""
    result = play(bus, "--yes", *args, "--seconds", "1", "--g", repr(truth["gravity"]))
    assert result.returncode == 0, \
        result.stdout + result.stderr + (daemon.read_log() if daemon else "")
    return result


@contextlib.contextmanager
def waiting_run(bus):
    """`calib-wizard run --yes` with the board in no pose of the design: a
    session that waits for a person who never comes.  Yields the process
    once the wizard waits; on leaving, Ctrl-C ends it, and its (stdout,
    stderr) are its `output`."""
    emuctl("orient", 1, 1, 1)
    run = subprocess.Popen([WIZARD, "--bus", bus.address, "run", "--yes"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for(lambda: json.loads(wizard(bus, "status", "--json").stdout)
                 ["wizard"]["state"] == "waiting", 30, "the run to start")
        yield run
    finally:
        run.send_signal(signal.SIGINT)
        run.output = run.communicate(timeout=30)


def ensure_ptys():
    """Make pseudo-terminals work in the emulator's private /dev.

    emulated-mpu6050 bind-mounts the host's /dev/ptmx node into its tmpfs
    /dev, where the kernel no longer finds the devpts instance beside it and
    openpty() fails with ENOENT.  Inside that private mount namespace (and
    only there) the devpts instance's own ptmx is bound over it instead.
    """
    try:
        master, slave = os.openpty()
        os.close(master)
        os.close(slave)
        return
    except OSError:
        pass
    if not os.environ.get("ACCELCAL_EMU_CONTROL"):
        raise RuntimeError("no pseudo-terminals here, and not in the emulator's namespace")
    subprocess.run(["mount", "--bind", "/dev/pts/ptmx", "/dev/ptmx"], check=True)


def tempdir():
    return tempfile.mkdtemp(prefix="accelcal-cli-")


@contextlib.contextmanager
def daemon_on_private_bus():
    """A private bus and accelcald on it, the board held at (1, 1, 1);
    yields (bus, daemon, truth, directory) and stops and removes them."""
    directory = tempdir()
    bus = PrivateBus(directory)
    ground_truth = truth()
    daemon = Daemon(directory, bus, ground_truth["gravity"])
    emuctl("orient", 1, 1, 1)
    try:
        yield bus, daemon, ground_truth, directory
    finally:
        daemon.stop()
        bus.stop()
        shutil.rmtree(directory, ignore_errors=True)
