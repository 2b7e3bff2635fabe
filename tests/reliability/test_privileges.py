# SPDX-License-Identifier: LGPL-2.1-or-later
"""Who may touch the sensor (issue 15), on the emulated MPU6050.

Group accelcal is the readers': it gets the readings socket and nothing
else.  The sensor belongs to the daemon's own user and group, accelcald:
/dev/iio:deviceN (0660) and write access to exactly the sysfs attributes the
daemon writes.  Here the rule's actions (conf/60-accelcal.rules, its RUN
program conf/accelcal-iio-permissions) are applied to the emulated device as
udev would apply them, starting from what earlier versions left (the whole
directory group accelcal, every attribute group-writable), with the users
from conf/sysusers.conf in a private user database; then

* a member of accelcal can open no attribute for writing and cannot open
  the device at all;
* the daemon's user can write exactly the attributes it writes (strace of
  accelcald on this device: sampling_frequency, buffer/{enable,length,
  watermark}, scan_elements/*_en; trigger/current_trigger when it is unset)
  and open the device;
* accelcald itself, run as accelcald:accelcald with accelcal as its only
  supplementary group (as accelcald.service runs it), streams, changes its
  rate on SIGHUP, saves a calibration into its store directory, gives its
  socket to group accelcal, and cannot write its own configuration; a reader
  in group accelcal reads the socket, anyone else is refused.

udev itself (matching, GROUP=, MODE=, RUN) on the real driver is checked in
the kernel rig (tests/kernel) where udevd runs."""

import errno
import glob
import grp
import json
import os
import pwd
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile

import pytest

from reliability import PATIENCE, calibrate, private_user_database, store_check, wait_until

from accelcal_bus import Client, EmuClient, PrivateBus, Readings, accelcald_path  # noqa: E402
from reachable import reachable  # noqa: E402
from sd_notify import NotifySocket  # noqa: E402

SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
RULE = os.path.join(SOURCE, "conf", "60-accelcal.rules")
HELPER = os.path.join(SOURCE, "conf", "accelcal-iio-permissions")
DEVICE = "/sys/bus/iio/devices/iio:device0"
NODE = "/dev/iio:device0"
NOBODY = 65534

# What accelcald writes through libiio 0.24 (strace -e openat on this very
# device, docs/reliability.md), relative to the device directory.
WRITTEN = ["sampling_frequency", "buffer/enable", "buffer/length", "buffer/watermark",
           "trigger/current_trigger",
           # hardware offsets (accelcald.conf(5)): the accelerometer's only
           "in_accel_x_calibbias", "in_accel_y_calibbias", "in_accel_z_calibbias"]

# Run as another user: which of the device's files it can open for writing,
# and how it fares opening the device node.
PROBE = os.path.join(SOURCE, "tests", "support", "open_probe.py")


def run(cmd, **kwargs):
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=PATIENCE, **kwargs)
    assert out.returncode == 0, "%s: %s%s" % (cmd, out.stdout, out.stderr)
    return out


def as_user(uid, gid, groups):
    return ["setpriv", "--reuid=%d" % uid, "--regid=%d" % gid,
            "--groups=" + ",".join(map(str, groups)) if groups else "--clear-groups"]


def rule_actions():
    """GROUP=, MODE=, RUN+= of the rule, and the names it matches."""
    text = open(RULE).read()
    names = re.search(r'ATTR\{name\}!="([^"]+)"', text).group(1).split("|")
    group = re.findall(r'^GROUP="([^"]+)"', text, re.M)
    mode = re.findall(r'MODE="([0-7]+)"', text)
    runs = re.findall(r'RUN\+="([^"]+)"', text)
    assert len(group) == 1 and len(mode) == 1 and len(runs) == 1, (group, mode, runs)
    return names, group[0], int(mode[0], 8), runs[0]


@pytest.fixture(scope="module")
def accounts():
    """The users of conf/sysusers.conf, in this namespace only."""
    with private_user_database():
        daemon = pwd.getpwnam("accelcald")
        yield {"uid": daemon.pw_uid, "gid": daemon.pw_gid,
               "readers": grp.getgrnam("accelcal").gr_gid}


@pytest.fixture(scope="module")
def applied(accounts):
    """The device as the rule leaves it, after an upgrade from the old rule."""
    names, group, mode, program = rule_actions()
    assert open(os.path.join(DEVICE, "name")).read().strip() in names
    assert group == "accelcald" and mode == 0o660
    # What the rule of earlier versions did (RUN+= chgrp -R accelcal, g+w on
    # every writable file; GROUP="accelcal"): the new one must take it back.
    real = os.path.realpath(DEVICE)
    run(["sh", "-c", "cd %s && chgrp -R accelcal . && "
         "find . -type f -perm -u=w -exec chmod g+w {} +" % real])
    os.chown(NODE, 0, accounts["readers"])
    # RUN+=: the program (udev looks for it in its own directory, where the
    # package installs it) with %p, the device path below /sys.
    argv = program.split()
    assert argv[0] == "accelcal-iio-permissions" and argv[1] == "/sys%p", argv
    run(["sh", HELPER, real] + argv[2:])
    # GROUP=, MODE= on the node, as udev applies them.
    os.chown(NODE, 0, grp.getgrnam(group).gr_gid)
    os.chmod(NODE, mode)
    return accounts


def probe(uid, gid, groups):
    out = run(as_user(uid, gid, groups) + [sys.executable, reachable(PROBE), DEVICE, NODE])
    return json.loads(out.stdout)


def expected_writable():
    paths = [p for p in WRITTEN if os.path.isfile(os.path.join(DEVICE, p))]
    paths += [os.path.relpath(p, DEVICE)
              for p in glob.glob(os.path.join(DEVICE, "scan_elements", "*_en"))]
    return sorted(paths)


def test_a_reader_can_neither_write_an_attribute_nor_open_the_device(applied):
    seen = probe(NOBODY, NOBODY, [applied["readers"]])
    assert seen["writable"] == [], "a member of accelcal can write %s" % seen["writable"]
    assert seen["node"] == {"r": "Permission denied", "rw": "Permission denied"}, seen["node"]
    # Nothing of the device is the readers' group any more.
    theirs = []
    for top, dirs, files in os.walk(os.path.realpath(DEVICE)):
        theirs += [os.path.join(top, f) for f in files + dirs
                   if os.lstat(os.path.join(top, f)).st_gid == applied["readers"]]
    assert theirs == [], theirs


def test_the_daemon_user_can_write_exactly_what_the_daemon_writes(applied):
    seen = probe(applied["uid"], applied["gid"], [applied["readers"]])
    assert seen["writable"] == expected_writable()
    assert "in_accel_scale" not in seen["writable"]
    assert "in_anglvel_x_calibbias" not in seen["writable"], "the gyroscope is not ours"
    assert [p for p in seen["writable"] if "calibbias" in p] == [
        "in_accel_%s_calibbias" % axis for axis in "xyz"]
    assert seen["node"]["rw"] == "ok", seen["node"]


@pytest.fixture
def daemon_as_its_user(applied):
    """accelcald as accelcald.service runs it: its user, its group, group
    accelcal besides; a config it may not write, a store directory of its
    own inside a directory it may not write (/etc/accelcal's layout)."""
    work = tempfile.mkdtemp(prefix="accelcal-priv.")
    os.chmod(work, 0o755)
    etc = os.path.join(work, "etc-accelcal")
    store = os.path.join(etc, "calibration")
    os.makedirs(store)
    os.chown(store, applied["uid"], applied["gid"])
    config = os.path.join(etc, "accelcald.conf")
    with open(config, "w") as f:
        f.write("[accelcald]\nrate = 50\n")
    run_dir = os.path.join(work, "run")
    os.makedirs(run_dir)
    os.chown(run_dir, applied["uid"], applied["gid"])
    with PrivateBus(work) as bus:
        notify = NotifySocket(work)
        os.chmod(notify.path, 0o777)
        env = dict(os.environ, NOTIFY_SOCKET=notify.path)
        log_path = os.path.join(work, "accelcald.log")
        socket_path = os.path.join(run_dir, "readings.sock")
        with open(log_path, "wb") as log:
            process = subprocess.Popen(
                as_user(applied["uid"], applied["gid"], [applied["readers"]]) +
                [reachable(accelcald_path()), "--config", config, "--bus", bus.address, "--socket",
                 socket_path, "--calibration", os.path.join(store, "calibration.conf"),
                 "--log-level", "debug"],
                env=env, stdout=log, stderr=log)
        text = lambda: open(log_path, errors="replace").read()  # noqa: E731
        try:
            wait_until(lambda: notify.has("READY", "1") or process.poll() is not None,
                       "READY=1 from accelcald as user accelcald")
            assert process.poll() is None, text()
            yield {"process": process, "bus": bus, "notify": notify, "socket": socket_path,
                   "config": config, "store": store, "etc": etc, "log": text}
        finally:
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                process.wait(timeout=20)
            notify.close()
            print(text()[-6000:])
            shutil.rmtree(work, ignore_errors=True)


def connect_as(uid, gid, groups, path):
    """errno of connect() to the readings socket as that user (0: accepted)
    and the first line read."""
    code = ("import socket, sys\n"
            "s = socket.socket(socket.AF_UNIX)\n"
            "s.settimeout(10)\n"
            "try:\n"
            "    s.connect(sys.argv[1])\n"
            "except OSError as e:\n"
            "    print(e.errno); sys.exit(0)\n"
            "print(0); print(s.makefile().readline().strip())\n")
    out = run(as_user(uid, gid, groups) + [sys.executable, "-c", code, path])
    lines = out.stdout.splitlines()
    return int(lines[0]), lines[1] if len(lines) > 1 else ""


def test_accelcald_runs_as_its_own_user_with_only_these_rights(daemon_as_its_user, applied):
    d = daemon_as_its_user
    status = open("/proc/%d/status" % d["process"].pid).read()
    assert re.search(r"^Uid:\s+%d\s" % applied["uid"], status, re.M), status
    readings = Readings(d["socket"])
    try:
        assert len(readings.accel(10)) == 10
    finally:
        readings.sock.close()
    # The socket it bound went to the readers' group (SupplementaryGroups=).
    st = os.stat(d["socket"])
    assert st.st_gid == applied["readers"] and stat.S_IMODE(st.st_mode) == 0o660
    code, hello = connect_as(NOBODY, NOBODY, [applied["readers"]], d["socket"])
    assert code == 0 and '"HELLO"' in hello, (code, hello)
    code, _ = connect_as(NOBODY, NOBODY, [], d["socket"])
    assert code == errno.EACCES

    # A rate change writes sampling_frequency, as the daemon's user.
    with open(d["config"], "w") as f:
        f.write("[accelcald]\nrate = 100\n")
    d["process"].send_signal(signal.SIGHUP)
    client = Client(d["bus"].address)
    try:
        wait_until(lambda: client.sensor_property("SampleRate") == 100.0, "the rate to become 100 Hz")
        assert open(os.path.join(DEVICE, "sampling_frequency")).read().strip() == "100"

        # Save into its own directory; nothing else in /etc/accelcal is its.
        with EmuClient() as emu:
            calibrate(client, emu, 9.80665)
        client.wizard.Save()
        saved = os.path.join(d["store"], "calibration.conf")
        wait_until(lambda: os.path.exists(saved), "the calibration to be saved")
        assert os.stat(saved).st_uid == applied["uid"]
        store_check(saved)
    finally:
        client.close()
    for target in (d["config"], os.path.join(d["etc"], "new.conf")):
        out = subprocess.run(as_user(applied["uid"], applied["gid"], [applied["readers"]]) +
                             ["sh", "-c", 'echo "[accelcald]" > "$1"', "sh", target],
                             capture_output=True, text=True, timeout=PATIENCE)
        assert out.returncode != 0 and "Permission denied" in out.stderr, (target, out)
    assert d["process"].poll() is None
