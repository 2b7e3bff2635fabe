# SPDX-License-Identifier: LGPL-2.1-or-later
"""conf/: the systemd units, D-Bus policy, polkit action, udev rule,
sysusers and tmpfiles entries, checked with the tools that will read them."""

import os
import shutil
import signal
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from packaging_support import (BUILD_ROOT, BUS_NAME, MAX_EXPOSURE, SOURCE_ROOT, exposure, run,
                               unit_settings, verify_units)

CONF = SOURCE_ROOT / "conf"
SERVICE = BUILD_ROOT / "conf" / "accelcald.service"
SOCKET = CONF / "accelcald.socket"
POLICY = CONF / "io.accelcal.Calibrator1.conf"
POLKIT = CONF / "io.accelcal.Calibrator1.policy"
POLKIT_DTD = Path("/usr/share/polkit-1/policyconfig-1.dtd")


def test_exposure_score_is_at_most_two():
    score, report = exposure(SERVICE)
    print(report)
    print(f"exposure of accelcald.service: {score}")
    assert score <= MAX_EXPOSURE, report


def test_service_has_the_agreed_settings():
    s = unit_settings(SERVICE)
    service = lambda key: s.get(("Service", key), [])
    assert service("Type") == ["notify"]
    assert service("WatchdogSec"), "no watchdog"
    assert service("Restart") == ["on-failure"]
    assert service("RuntimeDirectory") == ["accelcal"]
    assert service("User") == ["accelcal"]
    assert service("ProtectSystem") == ["strict"]
    assert service("ReadWritePaths") == ["/etc/accelcal"]
    assert service("DeviceAllow") == ["char-iio rw"]
    assert service("RestrictAddressFamilies") == ["AF_UNIX"]
    assert service("CapabilityBoundingSet") == [""]
    assert "@system-service" in service("SystemCallFilter")
    # Each would break IIO: /dev/iio:* hidden, /sys read-only.
    for forbidden in ("PrivateDevices", "ProtectKernelTunables"):
        assert not service(forbidden), f"{forbidden}= breaks IIO access"
    assert service("ExecStart") == ["/usr/sbin/accelcald"]


def test_socket_matches_the_contract():
    s = unit_settings(SOCKET)
    assert s[("Socket", "ListenStream")] == ["/run/accelcal/readings.sock"]
    assert s[("Socket", "SocketMode")] == ["0660"]
    assert s[("Socket", "SocketGroup")] == ["accelcal"]
    assert s[("Install", "WantedBy")] == ["sockets.target"]


def test_units_verify():
    code, problems = verify_units([SERVICE, SOCKET], {"/usr/sbin/accelcald": "/bin/true"})
    assert code == 0 and not problems, "\n".join(problems)


def test_xml_files_are_well_formed_and_valid():
    run(["xmllint", "--noout", str(POLICY)])
    run(["xmllint", "--noout", "--dtdvalid", str(POLKIT_DTD), str(POLKIT)])
    introspection = CONF / "io.accelcal.Calibrator1.xml"
    if introspection.exists():
        run(["xmllint", "--noout", str(introspection)])


def test_bus_policy_names_the_destination_in_every_rule():
    root = ET.parse(POLICY).getroot()
    owners = set()
    for policy in root.iter("policy"):
        who = policy.get("user") or policy.get("group") or policy.get("context")
        for rule in policy:
            attrs = rule.attrib
            if "own" in attrs:
                assert attrs["own"] == BUS_NAME, attrs
                if rule.tag == "allow":
                    owners.add(who)
                continue
            assert attrs.get("send_destination") == BUS_NAME, \
                f"<{rule.tag} {attrs}> in <policy {policy.attrib}> lacks send_destination"
            assert not any(k.startswith("receive_") for k in attrs), attrs
    assert owners == {"accelcal", "root"}, owners


def test_polkit_action_needs_admin():
    root = ET.parse(POLKIT).getroot()
    actions = {a.get("id"): a for a in root.iter("action")}
    assert set(actions) == {"io.accelcal.calibrate"}
    defaults = actions["io.accelcal.calibrate"].find("defaults")
    for kind in ("allow_any", "allow_inactive", "allow_active"):
        assert defaults.find(kind).text == "auth_admin_keep", kind


def test_udev_rule_starts_the_service_on_an_mpu6050():
    rules = (CONF / "60-accelcal.rules").read_text()
    assert 'SUBSYSTEM!="iio"' in rules
    assert "mpu6050" in rules
    assert 'TAG+="systemd", ENV{SYSTEMD_WANTS}+="accelcald.service"' in rules
    assert 'GROUP="accelcal", MODE="0660"' in rules


def test_sysusers_and_tmpfiles_make_user_and_store_directory(tmp_path):
    # A fresh root with an empty user database, as on a new board.
    (tmp_path / "etc").mkdir()
    for name in ("passwd", "group", "shadow", "gshadow"):
        (tmp_path / "etc" / name).write_text("root:x:0:0:root:/root:/bin/sh\n"
                                             if name == "passwd" else
                                             "root:x:0:\n" if name == "group" else "")
    run(["systemd-sysusers", f"--root={tmp_path}", str(CONF / "sysusers.conf")])
    passwd = (tmp_path / "etc" / "passwd").read_text()
    group = (tmp_path / "etc" / "group").read_text()
    user = next(l for l in passwd.splitlines() if l.startswith("accelcal:")).split(":")
    assert any(l.startswith("accelcal:") for l in group.splitlines()), group
    uid = int(user[2])
    assert 0 < uid < 1000, f"accelcal must be a system user, got uid {uid}"

    run(["systemd-tmpfiles", f"--root={tmp_path}", "--create", str(CONF / "tmpfiles.conf")])
    store = tmp_path / "etc" / "accelcal"
    assert store.is_dir()
    assert store.stat().st_uid == uid, "Save needs /etc/accelcal writable by accelcal"
    assert oct(store.stat().st_mode & 0o7777) == "0o755"


@pytest.fixture
def policy_bus(tmp_path):
    """A dbus-daemon configured like the system bus: default deny, our policy."""
    # The socket must be reachable by uid 65534; pytest's tmp_path is not.
    bus_dir = Path(tempfile.mkdtemp(prefix="accelcal-bus-"))
    bus_dir.chmod(0o755)
    socket = bus_dir / "bus"
    config = tmp_path / "bus.conf"
    config.write_text(f"""<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-BUS Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>system</type>
  <listen>unix:path={socket}</listen>
  <auth>EXTERNAL</auth>
  <policy context="default">
    <allow user="*"/>
    <deny own="*"/>
    <deny send_type="method_call"/>
    <allow send_destination="org.freedesktop.DBus"/>
    <allow receive_type="method_return"/>
    <allow receive_type="error"/>
    <allow receive_type="signal"/>
  </policy>
  <include>{POLICY}</include>
</busconfig>
""")
    daemon = subprocess.Popen(["dbus-daemon", f"--config-file={config}", "--nofork",
                               "--nopidfile", "--print-address"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    address = daemon.stdout.readline().strip()
    if not address:
        daemon.kill()
        pytest.fail(f"dbus-daemon refused the policy: {daemon.stderr.read()}")
    yield address
    daemon.send_signal(signal.SIGTERM)
    daemon.wait(timeout=10)
    shutil.rmtree(bus_dir, ignore_errors=True)


def request_name(address, as_nobody):
    cmd = ["dbus-send", f"--bus={address}", "--print-reply", "--dest=org.freedesktop.DBus",
           "/org/freedesktop/DBus", "org.freedesktop.DBus.RequestName",
           f"string:{BUS_NAME}", "uint32:4"]
    if as_nobody:
        cmd = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *cmd]
    return run(cmd, check=False)


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to act as another user")
def test_bus_policy_lets_only_root_and_accelcal_own_the_name(policy_bus):
    denied = request_name(policy_bus, as_nobody=True)
    assert denied.returncode != 0 and "AccessDenied" in denied.stderr, denied
    allowed = request_name(policy_bus, as_nobody=False)
    assert allowed.returncode == 0, allowed.stderr
