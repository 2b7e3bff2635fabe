# SPDX-License-Identifier: LGPL-2.1-or-later
"""accelcald on a bus configured like the system bus, whose only hole for
accelcal is the project's own policy (conf/io.accelcal.Calibrator1.conf,
included as system.d/*.conf are): what an unprivileged uid can and cannot
do, and who may connect to the readings socket.

Unlike tests/bus (an open bus, where the daemon alone refuses), here the
bus policy is part of what is tested: a policy that let 'nobody' own the
name, or that closed reading, fails these tests."""

import errno
import grp
import json
import os
import subprocess
import sys
import tempfile

import pytest

from reliability import (ERROR, PATIENCE, Accelcald, Client, private_user_database,
                         process_figures, sanitized)
from accelcal_bus import BUS_NAME, NOBODY, SENSOR, WIZARD, call_as  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GROUP = "accelcal"


class SystemLikeBus:
    """dbus-daemon with system-like-bus.conf.in, the policy file included."""

    def __init__(self, directory):
        self.directory = directory
        self.path = os.path.join(directory, "system_bus_socket")
        self.address = "unix:path=" + self.path
        self.config = os.path.join(directory, "system-like-bus.conf")

    def __enter__(self):
        with open(os.path.join(HERE, "system-like-bus.conf.in")) as f:
            text = f.read().replace("@POLICY@", os.environ["ACCELCAL_DBUS_POLICY"])
        with open(self.config, "w") as f:
            f.write(text)
        self.process = subprocess.Popen(
            ["dbus-daemon", "--nofork", "--nosyslog", "--config-file=" + self.config,
             "--address=" + self.address, "--print-address=1"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        if not self.process.stdout.readline():
            raise RuntimeError("dbus-daemon did not start: " + self.process.stderr.read().decode())
        return self

    def __exit__(self, *exc):
        self.process.terminate()
        self.process.wait(timeout=10)


@pytest.fixture(scope="module")
def group():
    """The group the readings socket belongs to, as the package makes it
    (conf/sysusers.conf), in this namespace only."""
    with private_user_database():
        yield grp.getgrnam(GROUP).gr_gid


@pytest.fixture(scope="module")
def system(group):
    with tempfile.TemporaryDirectory(prefix="accelcal-security.") as d:
        os.chmod(d, 0o755)
        with SystemLikeBus(d) as bus:
            daemon = Accelcald(bus, os.path.join(d, "daemon"))
            os.makedirs(daemon.directory, exist_ok=True)
            os.chmod(daemon.directory, 0o755)
            with daemon:
                yield bus, daemon


def assert_untouched(bus, daemon):
    """After an attack: the daemon runs, streams, and no session began."""
    c = Client(bus.address)
    try:
        assert c.sensor_property("State") == "streaming"
        assert c.wizard_property("State") == "idle"
        assert c.wizard_property("Owner") == ""
    finally:
        c.close()
    assert daemon.alive()


def as_nobody(bus, *steps):
    return call_as(NOBODY, bus.address, [list(s) for s in steps])[1:]


def test_nobody_can_read_properties_and_readings(system):
    bus, daemon = system
    results = as_nobody(bus, ["get", SENSOR, "State"], ["get", SENSOR, "Matrix"],
                        ["get", WIZARD, "State"],
                        [SENSOR, "GetReading", "", []],
                        ["org.freedesktop.DBus.Properties", "GetAll", "s", [SENSOR]])
    for r in results:
        assert "error" not in r, r
    assert results[0]["value"] == "streaming"
    assert len(results[1]["value"]) == 9
    assert results[2]["value"] == "idle"


@pytest.mark.parametrize("interface,method,signature,args", [
    (WIZARD, "Start", "a{sv}", [{}]),
    (WIZARD, "Save", "", []),
    (SENSOR, "Reset", "", []),
    (SENSOR, "Restore", "s", ["0123456789abcdef"]),
])
def test_nobody_cannot_start_save_or_reset(system, interface, method, signature, args):
    bus, daemon = system
    result = as_nobody(bus, [interface, method, signature, args])[0]
    # The policy lets the call through (reading must stay open) and the
    # daemon refuses it; a bus refusal (AccessDenied) would be as safe.
    assert result.get("error") in (ERROR + "NotAuthorized",
                                   "org.freedesktop.DBus.Error.AccessDenied"), result
    assert_untouched(bus, daemon)


def test_nobody_cannot_set_properties(system):
    bus, daemon = system
    result = as_nobody(bus, ["org.freedesktop.DBus.Properties", "Set", "ssv",
                             [SENSOR, "SampleRate", 10.0]])[0]
    assert result.get("error") == "org.freedesktop.DBus.Error.AccessDenied", result


def test_root_may_change_the_calibration(system):
    """The same bus does let root through: the refusals above are about
    the caller, not a bus that refuses everything."""
    bus, daemon = system
    c = Client(bus.address)
    try:
        c.start()
        assert c.wizard_property("Owner") == c.unique_name()
        c.wizard.Cancel()
    finally:
        c.close()


OWN_NAME = r"""
import sys, dbus
c = dbus.bus.BusConnection(sys.argv[1])
try:
    print(int(c.request_name(sys.argv[2], dbus.bus.NAME_FLAG_DO_NOT_QUEUE)))
except dbus.DBusException as e:
    print(e.get_dbus_name())
"""


@pytest.mark.parametrize("name", [BUS_NAME, "io.accelcal.Calibrator1.Impostor"])
def test_nobody_cannot_own_the_bus_name(system, name):
    bus, daemon = system
    out = subprocess.run(["setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY,
                          "--clear-groups", sys.executable, "-c", OWN_NAME, bus.address, name],
                         capture_output=True, text=True, timeout=PATIENCE)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "org.freedesktop.DBus.Error.AccessDenied", out.stdout
    # The daemon still owns its name.
    c = Client(bus.address)
    try:
        assert c.connection.get_name_owner(BUS_NAME) != ""
        assert c.sensor_property("State") == "streaming"
    finally:
        c.close()


CONNECT = r"""
import json, socket, sys
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.settimeout(30)
try:
    s.connect(sys.argv[1])
except OSError as e:
    print("refused errno=%d" % e.errno)
    sys.exit(0)
print(json.loads(s.makefile().readline())["class"])
"""


def connect_as(path, uid, groups):
    args = ["setpriv", "--reuid=%d" % uid, "--regid=%d" % uid]
    args += ["--groups=" + ",".join(str(g) for g in groups)] if groups else ["--clear-groups"]
    out = subprocess.run(args + [sys.executable, "-c", CONNECT, path],
                         capture_output=True, text=True, timeout=PATIENCE)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_readings_socket_is_0660_group_accelcal(system, group):
    bus, daemon = system
    st = os.stat(daemon.socket)
    assert st.st_mode & 0o777 == 0o660, oct(st.st_mode)
    assert st.st_gid == group


def test_only_members_of_group_accelcal_may_connect_to_the_readings_socket(system, group):
    bus, daemon = system
    assert connect_as(daemon.socket, NOBODY, []) == "refused errno=%d" % errno.EACCES
    assert connect_as(daemon.socket, NOBODY, [group]) == "HELLO"


# Hostile callers (issue 15).  Figures go to docs/reliability.md.

BIG_START = r"""
import json, sys, time, dbus
count = int(sys.argv[2])
c = dbus.bus.BusConnection(sys.argv[1])
wizard = dbus.Interface(c.get_object("io.accelcal.Calibrator1", "/io/accelcal/Calibrator1",
                                     introspect=False), "io.accelcal.Calibrator1.Wizard")
options = dbus.Dictionary({"%x" % i: dbus.Boolean(True) for i in range(count)}, signature="sv")
began = time.monotonic()
try:
    wizard.Start(options, timeout=120)
    result = {"value": None}
except dbus.DBusException as e:
    result = {"error": e.get_dbus_name(), "message": e.get_dbus_message()[:200]}
result["seconds"] = time.monotonic() - began
print(json.dumps(result))
"""


PROBE = r"""
import json, sys, time, dbus
c = dbus.bus.BusConnection(sys.argv[1])
o = c.get_object("io.accelcal.Calibrator1", "/io/accelcal/Calibrator1", introspect=False)
worst, end = 0.0, time.monotonic() + float(sys.argv[2])
while time.monotonic() < end:
    began = time.monotonic()
    o.Get("io.accelcal.Calibrator1.Sensor", "State", dbus_interface=dbus.PROPERTIES_IFACE)
    worst = max(worst, time.monotonic() - began)
    time.sleep(0.02)
print(json.dumps({"worst": worst}))
"""


def peak_rss_kb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return None


def test_a_huge_start_dictionary_is_refused_while_read(system):
    """Start(a{sv}) with a million unknown keys from 'nobody': refused after
    the first few dozen entries, before anything is built; the daemon's
    memory stays where it was and it keeps answering."""
    bus, daemon = system
    pid = daemon.process.pid
    _, rss_before = process_figures(pid)
    peak_before = peak_rss_kb(pid)
    probe = subprocess.Popen([sys.executable, "-c", PROBE, bus.address, "12"],
                             stdout=subprocess.PIPE, text=True)
    out = subprocess.run(["setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY,
                          "--clear-groups", sys.executable, "-c", BIG_START, bus.address,
                          "1000000"], capture_output=True, text=True, timeout=300)
    probed = json.loads(probe.communicate(timeout=60)[0])
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    _, rss_after = process_figures(pid)
    peak_after = peak_rss_kb(pid)
    print("big dictionary: %s; RSS %d -> %d kB, peak %d -> %d kB; worst Get %.3f s" %
          (result, rss_before, rss_after, peak_before, peak_after, probed["worst"]))
    assert result.get("error") == ERROR + "InvalidArgs", result
    assert "too many" in result["message"].lower(), result
    # The message itself (about 24 MB) has to pass through sd-bus's buffer;
    # nothing is built from it beyond the bound.
    if not sanitized(pid):
        assert peak_after - peak_before < 40 * 1024, (peak_before, peak_after)
        assert rss_after - rss_before < 16 * 1024, (rss_before, rss_after)
    # The worst property read is a figure (docs/reliability.md), not a
    # check: much of it is dbus-daemon relaying the 24 MB message.
    assert_untouched(bus, daemon)
