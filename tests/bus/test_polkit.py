# SPDX-License-Identifier: LGPL-2.1-or-later
"""Authorization through the real polkitd on the test bus.

polkitd runs beside accelcald on the private bus (DBUS_SYSTEM_BUS_ADDRESS),
with the project's action (conf/io.accelcal.Calibrator1.policy) and one
rule of the test's own: 'nobody' may calibrate, nobody else without
authenticating.  The bind mounts stay inside the emulator's private mount
namespace."""

import json
import os
import shutil
import subprocess
import sys
import time

import dbus
import pytest

from accelcal_bus import (ERROR, NOBODY, PATIENCE, SENSOR, WIZARD, Client,
                          call_as, wait_until)

POLKITD = "/usr/lib/polkit-1/polkitd"
DAEMON_UID = 1  # 'daemon': a user the rule does not name
RULE = """polkit.addRule(function(action, subject) {
    if (action.id == "io.accelcal.calibrate" && subject.user == "nobody")
        return polkit.Result.YES;
});
"""
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


@pytest.fixture(scope="module")
def polkit(workdir):
    actions = os.path.join(workdir, "polkit-actions")
    rules = os.path.join(workdir, "polkit-rules")
    os.makedirs(actions)
    os.makedirs(rules)
    shutil.copy(os.path.join(SOURCE, "conf", "io.accelcal.Calibrator1.policy"), actions)
    with open(os.path.join(rules, "50-accelcal-test.rules"), "w") as f:
        f.write(RULE)
    for d in (actions, rules):
        os.chmod(d, 0o755)
    mounts = [(actions, "/usr/share/polkit-1/actions"), (rules, "/etc/polkit-1/rules.d")]
    for source, target in mounts:
        subprocess.run(["mount", "--bind", source, target], check=True)
    yield
    for _, target in mounts:
        subprocess.run(["umount", target], check=True)


@pytest.fixture(scope="module")
def polkit_bus(bus, polkit, workdir):
    log = open(os.path.join(workdir, "polkitd.log"), "wb")
    process = subprocess.Popen([POLKITD, "--no-debug"], stdout=log, stderr=log,
                               env=dict(os.environ, DBUS_SYSTEM_BUS_ADDRESS=bus.address))
    watcher = dbus.bus.BusConnection(bus.address)
    wait_until(lambda: watcher.name_has_owner("org.freedesktop.PolicyKit1"), "polkitd on the bus")
    watcher.close()
    yield bus
    process.terminate()
    process.wait(timeout=20)


@pytest.fixture
def client(daemon, polkit_bus):
    c = Client(polkit_bus.address)
    yield c
    c.close()


def test_polkit_allows_whom_its_rules_allow(client, polkit_bus):
    steps = [[WIZARD, "Start", "a{sv}", [{}]],
             ["get", WIZARD, "Owner"],
             ["get", WIZARD, "State"],
             [WIZARD, "Cancel", "", []]]
    name, started, owner, state, cancelled = call_as(NOBODY, polkit_bus.address, steps)
    assert "error" not in started, started
    assert owner["value"] == name["name"]
    assert state["value"] == "waiting"
    assert "error" not in cancelled, cancelled
    wait_until(lambda: client.wizard_property("State") == "idle", "the session to end")


def test_polkit_allows_reset_to_whom_its_rules_allow(client, polkit_bus):
    _, reset = call_as(NOBODY, polkit_bus.address, [[SENSOR, "Reset", "", []]])
    assert "error" not in reset, reset
    assert client.sensor_property("Calibrated") is False


def test_polkit_allows_restore_to_whom_its_rules_allow(client, polkit_bus):
    # Past polkit, the daemon looks the id up: an unknown one is the answer.
    _, restore = call_as(NOBODY, polkit_bus.address, [[SENSOR, "Restore", "s", ["f" * 32]]])
    assert restore.get("error") == ERROR + "InvalidArgs", restore
    assert "No calibration" in restore["message"]


def test_polkit_refuses_others(client, polkit_bus, daemon):
    steps = [[WIZARD, "Start", "a{sv}", [{}]], [SENSOR, "Reset", "", []], [WIZARD, "Save", "", []],
             [SENSOR, "Restore", "s", ["f" * 32]]]
    _, start, reset, save, restore = call_as(DAEMON_UID, polkit_bus.address, steps)
    for result in (start, reset, save, restore):
        assert result.get("error") == ERROR + "NotAuthorized", result
        # auth_admin_keep without an agent: polkit wants a password.
        assert "authentication required" in result["message"] or "denied" in result["message"]
    assert client.wizard_property("State") == "idle"
    assert daemon.alive()


def test_bad_arguments_are_refused_before_asking_polkit(polkit_bus, daemon):
    before = daemon.log_text().count("Asked polkit")
    _, start = call_as(DAEMON_UID, polkit_bus.address,
                       [[WIZARD, "Start", "a{sv}", [{"poses": "nine"}]]])
    assert start.get("error") == ERROR + "InvalidArgs", start
    assert daemon.log_text().count("Asked polkit") == before


# 'daemon' asks for interactive authorization many times at once, as an
# attacker would: 50 calls on each of several connections (the bus limits
# each connection's own pending calls); prints once the calls are on their
# way, then what each got.
FLOOD = r"""
import json, sys
from gi.repository import Gio, GLib
address, member, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
interface = "io.accelcal.Calibrator1.Sensor" if member == "Reset" else "io.accelcal.Calibrator1.Wizard"
args = None if member == "Reset" else GLib.Variant("(a{sv})", ({},))
connections = [Gio.DBusConnection.new_for_address_sync(
    address, Gio.DBusConnectionFlags.AUTHENTICATION_CLIENT |
    Gio.DBusConnectionFlags.MESSAGE_BUS_CONNECTION, None, None) for _ in range(count // 50)]
loop = GLib.MainLoop()
results = []
def done(connection, result):
    try:
        connection.call_finish(result)
        results.append("ok")
    except GLib.Error as e:
        results.append(Gio.DBusError.get_remote_error(e) or e.message)
    if len(results) == count:
        loop.quit()
for i in range(count):
    connections[i % len(connections)].call(
        "io.accelcal.Calibrator1", "/io/accelcal/Calibrator1", interface, member, args, None,
        Gio.DBusCallFlags.ALLOW_INTERACTIVE_AUTHORIZATION, 120000, None, done)
for c in connections:
    c.flush_sync(None)
print("sent", flush=True)
loop.run()
print(json.dumps(results))
"""


@pytest.mark.parametrize("member", ["Reset", "Start"])
def test_a_flood_of_interactive_authorizations_leaves_room_for_others(client, polkit_bus,
                                                                      daemon, member):
    """200 concurrent interactive calls from one unprivileged uid get one
    polkit check between them (the rest: Busy), the daemon's pending checks
    stay below the bus's pending-reply limit, and a caller polkit allows is
    answered in the same moment."""
    flood = subprocess.Popen(["setpriv", "--reuid=%d" % DAEMON_UID, "--regid=%d" % DAEMON_UID,
                              "--clear-groups", sys.executable, "-c", FLOOD,
                              polkit_bus.address, member, "200"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert flood.stdout.readline().strip() == "sent", flood.stderr.read()
        began = time.monotonic()
        steps = [[SENSOR, "Reset", "", []]] if member == "Reset" else \
            [[WIZARD, "Start", "a{sv}", [{}]], [WIZARD, "Cancel", "", []]]
        legitimate = call_as(NOBODY, polkit_bus.address, steps)[1]
        seconds = time.monotonic() - began
        out, err = flood.communicate(timeout=PATIENCE)
    finally:
        if flood.poll() is None:
            flood.kill()
    results = json.loads(out.splitlines()[-1])
    counts = {name: results.count(name) for name in set(results)}
    print("flood of %s: %s; the allowed caller answered in %.3f s: %s" %
          (member, counts, seconds, legitimate))
    assert "error" not in legitimate, legitimate
    assert len(results) == 200
    # One check for the uid at a time: the rest are Busy at once.
    assert counts.get(ERROR + "Busy", 0) >= 190, counts
    assert set(counts) <= {ERROR + "Busy", ERROR + "NotAuthorized"}, counts
    assert "LimitsExceeded" not in daemon.log_text()
    assert daemon.alive()
