# SPDX-License-Identifier: LGPL-2.1-or-later
"""The guest side of the system rig: the booted system (systemd as PID 1,
udev, D-Bus, polkit) with the packages installed by apt, seen as its users
see it.  Shared by tests/system (meson suite `system`) and the
autopkgtests of debian/tests (docs/system-rig.md).

Everything here goes through the installed product: apt, systemctl,
busctl on the system bus, the readings socket, the client libraries.
"""
import grp
import hashlib
import json
import os
import pwd
import subprocess
from pathlib import Path

import chip

BUS_NAME = "io.accelcal.Calibrator1"
OBJECT_PATH = "/io/accelcal/Calibrator1"
SENSOR = "io.accelcal.Calibrator1.Sensor"
SERVICE = "accelcald.service"
SOCKET_UNIT = "accelcald.socket"
SOCKET = Path("/run/accelcal/readings.sock")
CONF_DIR = Path("/etc/accelcal")
STORE_DIR = CONF_DIR / "calibration"
PACKAGES = ["accelcal", "calib-wizard", "libaccelcal0", "python3-accelcal"]


def run(*cmd, check=True, user=None, env=None, timeout=300) -> subprocess.CompletedProcess:
    """Runs cmd (as `user` through runuser when given), capturing text."""
    if user is not None:
        cmd = ("runuser", "-u", user, "--", *cmd)
    proc = subprocess.run(cmd, text=True, capture_output=True, env=env, timeout=timeout)
    if check and proc.returncode:
        raise AssertionError(f"{' '.join(map(str, cmd))} exited {proc.returncode}\n"
                             f"stdout:\n{proc.stdout}\nstderr:\n{proc.stderr}")
    return proc


def wait_for(predicate, what: str, deadline_s: float = 60.0):
    """Polls a predicate that runs programs until it is truthy: the emulated
    guest is slow and its speed varies with the host's load; the deadline
    only bounds a hang."""
    return chip.wait_for(predicate, what, deadline_s, period_s=0.2)


def systemctl(*args, check=False) -> str:
    return run("systemctl", *args, check=check).stdout.strip()


def unit_property(unit: str, name: str) -> str:
    return systemctl("show", "-P", name, unit)


def is_active(unit: str) -> str:
    return systemctl("is-active", unit)


def main_pid() -> int:
    return int(unit_property(SERVICE, "MainPID") or 0)


def testbed() -> bool:
    """An autopkgtest testbed (debian/tests/system): autopkgtest installed
    the packages; the rig (tests/system) installs its .debs itself."""
    return os.environ.get("ACCELCAL_TESTBED") == "isolation-machine"


def deb_dir() -> Path:
    """The .debs to install: those the packaging suite built in this run."""
    path = os.environ.get("ACCELCAL_DEB_DIR")
    if not path:
        raise AssertionError("ACCELCAL_DEB_DIR is not set: the system suite installs the .debs "
                             "that the packaging suite built (run --suite packaging first)")
    return Path(path)


def debs(names=PACKAGES) -> list:
    """What apt installs: the .deb files, or on a testbed the packages by
    name from autopkgtest's archive."""
    if testbed():
        return list(names)
    found = []
    for name in names:
        matches = sorted(deb_dir().glob(f"{name}_*.deb"))
        if len(matches) != 1:
            raise AssertionError(f"expected one {name}_*.deb in {deb_dir()}, found {matches}: "
                                 "the packaging suite (packaging-deb) leaves them there")
        found.append(matches[0])
    return found


def apt_install(*args) -> subprocess.CompletedProcess:
    """apt-get as a vendor's image build runs it: no network, no prompts; the
    dependencies come from what is installed."""
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    return run("apt-get", "install", "-y", "-q", "--no-install-recommends", "-o",
               "Dpkg::Use-Pty=0", *map(str, args), env=env)


def installed() -> bool:
    proc = run("dpkg-query", "-W", "-f=${Status}", "accelcal", check=False)
    return proc.returncode == 0 and "install ok installed" in proc.stdout


def ensure_installed() -> None:
    if not installed():
        apt_install(*debs())


def uid(user: str) -> int:
    return pwd.getpwnam(user).pw_uid


def gid(group: str) -> int:
    return grp.getgrnam(group).gr_gid


def add_user(name: str, *groups: str) -> None:
    """A person's account (a login user, uid >= 1000)."""
    try:
        pwd.getpwnam(name)
    except KeyError:
        run("useradd", "--create-home", "--shell", "/bin/sh", name)
    for group in groups:
        run("usermod", "-a", "-G", group, name)


def busctl(*args, check=True, user=None) -> subprocess.CompletedProcess:
    return run("busctl", "--system", "--json=short", *args, check=check, user=user)


def bus_get(interface: str, name: str):
    out = busctl("get-property", BUS_NAME, OBJECT_PATH, interface, name).stdout
    return json.loads(out)["data"]


def sensor_state() -> str:
    proc = busctl("get-property", BUS_NAME, OBJECT_PATH, SENSOR, "State", check=False)
    return json.loads(proc.stdout)["data"] if proc.returncode == 0 else ""


def wait_state(state: str, deadline_s: float = 90.0) -> None:
    wait_for(lambda: sensor_state() == state, f"Sensor.State {state}", deadline_s)


def readings(count: int, user=None) -> list:
    """`count` ACCEL readings from the socket, read with the installed
    Python module, as `user` (root when None)."""
    script = ("import accelcal, json, sys\n"
              "with accelcal.Client(reconnect=False) as c:\n"
              f"    for _ in range({count}):\n"
              "        r = c.read(timeout=60)\n"
              "        print(json.dumps([r.seq, r.x, r.y, r.z]))\n")
    out = run("python3", "-c", script, user=user).stdout
    return [json.loads(line) for line in out.splitlines()]


def tree_state(*roots: Path) -> dict:
    """{path: (mode, uid, gid, content)} under roots, content being a
    file's SHA-256 or a link's target: what a reinstall must leave as it
    was (times may change: a link re-created the same is the same)."""
    state = {}
    for root in roots:
        for path in [root, *root.rglob("*")] if root.exists() else []:
            st = path.lstat()
            if path.is_symlink():
                content = os.readlink(path)
            elif path.is_file():
                content = hashlib.sha256(path.read_bytes()).hexdigest()
            else:
                content = None
            state[str(path)] = (st.st_mode, st.st_uid, st.st_gid, content)
    return state
