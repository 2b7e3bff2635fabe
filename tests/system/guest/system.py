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
import re
import subprocess
import time
from pathlib import Path

import chip

BUS_NAME = "io.accelcal.Calibrator1"
OBJECT_PATH = "/io/accelcal/Calibrator1"
SENSOR = "io.accelcal.Calibrator1.Sensor"
WIZARD = "io.accelcal.Calibrator1.Wizard"
SERVICE = "accelcald.service"
SOCKET_UNIT = "accelcald.socket"
SOCKET = Path("/run/accelcal/readings.sock")
CONF_DIR = Path("/etc/accelcal")
STORE_DIR = CONF_DIR / "calibration"
PACKAGES = ["accelcal", "calib-wizard", "libaccelcal0", "python3-accelcal"]
# A command that takes this long under emulation is named in the log, with
# its time.
SLOW_S = 3.0


def run(*cmd, check=True, user=None, env=None, timeout=300) -> subprocess.CompletedProcess:
    """Runs cmd (as `user` through runuser when given), capturing text."""
    if user is not None:
        cmd = ("runuser", "-u", user, "--", *cmd)
    started = time.monotonic()
    proc = subprocess.run(cmd, text=True, capture_output=True, env=env, timeout=timeout)
    took = time.monotonic() - started
    if took >= SLOW_S:  # where the rig's time goes (docs/system-rig.md, "Time")
        print(f"    [{took:.1f} s] {' '.join(map(str, cmd))[:100]}", flush=True)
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


def accounts() -> list:
    """The lines of /etc/passwd and /etc/group that are the packages'."""
    lines = []
    for database in ("/etc/passwd", "/etc/group"):
        lines += [line for line in Path(database).read_text().splitlines()
                  if line.split(":")[0] in ("accelcald", "accelcal")]
    return lines


def unit_states() -> dict:
    return {unit: (systemctl("is-enabled", unit), is_active(unit))
            for unit in (SERVICE, SOCKET_UNIT)}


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


# The earlier version the rig installs first and upgrades from: this run's
# packages with a lower version (`~` sorts before anything), repacked.  Their
# files are the same bytes, so an upgrade from them to this run's is also the
# reinstall that must change nothing but the version.
OLDER = "~rig.older"
RIG_STATE = Path("/var/tmp/accelcal-rig")  # on the guest's disk: both boots see it
# The file list before the first install (test_install), for test_purge.
FILE_LIST_BEFORE = RIG_STATE / "file-list-before-install.json"


def version_of(deb: Path) -> str:
    return run("dpkg-deb", "-f", str(deb), "Version").stdout.strip()


def installed_version(name: str = "accelcal") -> str:
    return run("dpkg-query", "-W", "-f=${Version}", name).stdout.strip()


def deb_files() -> list:
    """This run's .debs as files; on an autopkgtest testbed, downloaded from
    the archive autopkgtest installed them from."""
    if not testbed():
        return debs()
    directory = RIG_STATE / "current"
    if not directory.is_dir():
        directory.mkdir(parents=True)
        subprocess.run(["apt-get", "download", *PACKAGES], cwd=directory, check=True,
                       capture_output=True, timeout=600)
    return sorted(directory.glob("*.deb"))


def older_debs() -> list:
    """deb_files() with the version, and the exact-version relations between
    them, lowered by OLDER (made once, kept for the next boot)."""
    directory = RIG_STATE / "older"
    directory.mkdir(parents=True, exist_ok=True)
    made = []
    for deb in deb_files():
        version = version_of(deb)
        older = directory / f"{deb.stem}{OLDER}.deb"
        if not older.exists():
            tree = directory / deb.stem
            run("rm", "-rf", str(tree))
            run("dpkg-deb", "-R", str(deb), str(tree))
            control = tree / "DEBIAN" / "control"
            text = re.sub(rf"^Version: {re.escape(version)}$", f"Version: {version}{OLDER}",
                          control.read_text(), flags=re.M)
            control.write_text(text.replace(f"(= {version})", f"(= {version}{OLDER})"))
            run("dpkg-deb", "-Zgzip", "-z1", "--build", str(tree), str(older))
            run("rm", "-rf", str(tree))
        made.append(older)
    return made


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


def package_files() -> list:
    listed = run("dpkg", "-L", *PACKAGES).stdout.split()
    return [Path(p) for p in listed if os.path.lexists(p) and not Path(p).is_dir()]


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


def run_wizard_turning_the_board(chip, user: str, args, deadline_s: float = 400.0):
    """Runs `calib-wizard ARGS` as `user` and, like the person it asks,
    turns the board (the chip's parameters) to each pose the wizard
    announces on the bus.  Returns (exit status, stdout, stderr)."""
    wizard = subprocess.Popen(["runuser", "-u", user, "--", "calib-wizard", *args],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    asked, deadline = 0, time.monotonic() + deadline_s
    while wizard.poll() is None and time.monotonic() < deadline:
        proc = busctl("get-property", BUS_NAME, OBJECT_PATH, WIZARD, "Pose", check=False)
        pose = json.loads(proc.stdout)["data"] if proc.returncode == 0 else 0
        if pose and pose != asked:
            out = busctl("call", BUS_NAME, OBJECT_PATH, WIZARD, "DescribePose", "u",
                         str(pose)).stdout
            chip.set_accel(json.loads(out)["data"][2])
            asked = pose
        time.sleep(0.3)
    if wizard.poll() is None:
        wizard.kill()
    out, err = wizard.communicate()
    return wizard.returncode, out, err


# The file lists that an install and a purge must leave as they found them:
# the trees the packages write at run time (configuration, state, units)
# recursively, and the directories of the packages' own files one level
# deep (/usr/lib has thousands of files).
FILE_LIST_TREES = [Path("/etc"), Path("/var/lib"), Path("/run/accelcal"),
                   Path("/lib/systemd/system")]
# Changed rightly by an install and a purge, or by the tests themselves:
# the package managers' records (dpkg, apt, ucf, and PackageKit's apt hook
# where it is installed), the linker cache, systemd's own state (the
# watchdog test's SIGABRT may leave a core dump), the accounts the tests
# add (useradd keeps backups of the databases) and the polkit rule a test
# writes.  The system users stay after a purge, as Debian policy advises.
FILE_LIST_IGNORED = re.compile(
    r"^/var/lib/(dpkg|apt|ucf|PackageKit)(/|$)|^/etc/ld\.so\.cache$"
    r"|^/var/lib/systemd/(catalog|coredump|random-seed|timers|timesync|pstore|linger)(/|$)"
    r"|^/etc/(passwd|group|shadow|gshadow|subuid|subgid)-$|^/etc/polkit-1/rules\.d/50-accelcal\.rules$"
    r"|^/var/lib/polkit-1(/|$)")


def package_directories(files: list) -> list:
    """The directories that the .debs put files in."""
    directories = set()
    for deb in files:
        for line in run("dpkg-deb", "-c", str(deb)).stdout.splitlines():
            if not line.startswith("d"):
                path = line.split()[5].removeprefix(".")
                directories.add(str(Path(path).parent))
    return sorted(directories)


def file_list(directories: list) -> list:
    paths = set()
    for root in FILE_LIST_TREES:
        if root.exists():
            paths.add(str(root))
        for top, subdirectories, files in os.walk(root):
            # Not into what is ignored (dpkg's database is thousands of files).
            subdirectories[:] = [d for d in subdirectories
                                 if not FILE_LIST_IGNORED.search(os.path.join(top, d))]
            paths.update(os.path.join(top, name) for name in subdirectories + files)
    for directory in map(Path, directories):
        if directory.is_dir():
            paths.update(str(p) for p in directory.iterdir())
    return sorted(p for p in paths if not FILE_LIST_IGNORED.search(p))


def purge() -> None:
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    run("apt-get", "purge", "-y", "-q", "-o", "Dpkg::Use-Pty=0", *PACKAGES, env=env)
