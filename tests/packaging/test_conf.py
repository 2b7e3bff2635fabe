# SPDX-License-Identifier: LGPL-2.1-or-later
"""conf/: the systemd units, D-Bus policy, polkit action, udev rule,
sysusers and tmpfiles entries, checked with the tools that will read them."""

import os
import re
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
    # Its own user and group; the readers' group only to hand them a socket.
    assert service("User") == ["accelcald"]
    assert service("Group") == ["accelcald"]
    assert service("SupplementaryGroups") == ["accelcal"]
    assert service("ProtectSystem") == ["strict"]
    # The store directory alone: accelcald.conf next to it stays out of reach.
    assert service("ReadWritePaths") == ["/etc/accelcal/calibration"]
    # systemd would chown a ConfigurationDirectory= to User=.
    assert not service("ConfigurationDirectory")
    assert service("DeviceAllow") == ["char-iio rw"]
    assert service("RestrictAddressFamilies") == ["AF_UNIX"]
    assert service("CapabilityBoundingSet") == [""]
    assert "@system-service" in service("SystemCallFilter")
    # Each would break IIO: /dev/iio:* hidden, /sys read-only.
    for forbidden in ("PrivateDevices", "ProtectKernelTunables"):
        assert not service(forbidden), f"{forbidden}= breaks IIO access"
    assert service("ExecStart") == ["/usr/sbin/accelcald"]


def test_descriptor_limit_covers_the_largest_max_clients():
    """One descriptor per client: LimitNOFILE= is the largest max-clients
    the daemon accepts plus 256 for its own and its reserve."""
    limit = unit_settings(SERVICE)[("Service", "LimitNOFILE")]
    assert len(limit) == 1 and limit[0].isdigit(), limit
    accelcald = BUILD_ROOT / "daemon" / "service" / "accelcald"
    largest = 4096
    with tempfile.NamedTemporaryFile("w", suffix=".conf") as empty:
        for count, accepted in ((largest, True), (largest + 1, False)):
            # Settings are checked before anything is opened: a refused value
            # exits at once with the reason, an accepted one goes on to fail
            # on the bus that is not there.
            result = run([str(accelcald), "--config", empty.name, "--max-clients", str(count),
                          "--bus", "unix:path=/nonexistent", "--socket", "/nonexistent/s"],
                         check=False, timeout=30)
            refused = "max-clients" in result.stderr
            assert result.returncode != 0 and refused != accepted, (count, result.stderr)
    assert int(limit[0]) == largest + 256, limit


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
    assert owners == {"accelcald", "root"}, owners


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


def test_udev_rule_gives_the_sensor_to_the_daemon_group_only():
    """The device node and the attributes go to group accelcald; the readers'
    group accelcal is not named by any assignment (only by the helper, to
    take back what earlier versions gave it)."""
    rules = (CONF / "60-accelcal.rules").read_text()
    code = [line for line in rules.splitlines() if line and not line.startswith("#")]
    assert 'GROUP="accelcald", MODE="0660"' in code
    assert 'RUN+="accelcal-iio-permissions /sys%p accelcald"' in code
    assert not [line for line in code if re.search(r"(?<![\w-])accelcal(?![\w-])", line)], code
    helper = (CONF / "accelcal-iio-permissions").read_text()
    assert os.access(CONF / "accelcal-iio-permissions", os.X_OK)
    run(["sh", "-n", str(CONF / "accelcal-iio-permissions")])
    # Never a blanket grant: only the named attributes ("$@") are given to
    # the group or made group-writable, nothing recursive.
    grants = [l.strip() for l in helper.splitlines()
              if not l.lstrip().startswith("#") and ("g+w" in l or 'chgrp "$group"' in l)]
    assert grants == ['chgrp "$group" "$@"', 'find "$@" -prune -perm -u=w -exec chmod g+w {} +'], \
        grants


def fresh_root():
    """An empty root with a user database holding only root, reachable by
    other users (pytest's tmp_path is root's alone)."""
    root = Path(tempfile.mkdtemp(prefix="accelcal-root-"))
    root.chmod(0o755)
    (root / "etc").mkdir()
    for name in ("passwd", "group", "shadow", "gshadow"):
        (root / "etc" / name).write_text("root:x:0:0:root:/root:/bin/sh\n"
                                         if name == "passwd" else
                                         "root:x:0:\n" if name == "group" else "")
    return root


def entry(root, database, name):
    lines = (root / "etc" / database).read_text().splitlines()
    found = [l.split(":") for l in lines if l.startswith(name + ":")]
    assert found, f"{name} not in {database}: {lines}"
    return found[0]


def test_sysusers_and_tmpfiles_make_users_and_store_directory():
    root = fresh_root()
    try:
        run(["systemd-sysusers", f"--root={root}", str(CONF / "sysusers.conf")])
        user = entry(root, "passwd", "accelcald")
        uid, gid = int(user[2]), int(user[3])
        assert 0 < uid < 1000, f"accelcald must be a system user, got uid {uid}"
        assert int(entry(root, "group", "accelcald")[2]) == gid
        readers = entry(root, "group", "accelcal")
        assert int(readers[2]) != gid and readers[3] == "", readers

        run(["systemd-tmpfiles", f"--root={root}", "--create", str(CONF / "tmpfiles.conf")])
        etc = root / "etc" / "accelcal"
        store = etc / "calibration"
        assert (etc.stat().st_uid, etc.stat().st_gid) == (0, 0), "accelcald.conf's dir is root's"
        assert oct(etc.stat().st_mode & 0o7777) == "0o755"
        assert (store.stat().st_uid, store.stat().st_gid) == (uid, gid), \
            "Save needs /etc/accelcal/calibration writable by accelcald"
        assert oct(store.stat().st_mode & 0o7777) == "0o755"
    finally:
        shutil.rmtree(root, ignore_errors=True)


def test_tmpfiles_take_etc_accelcal_back_from_an_earlier_version():
    """Earlier versions made /etc/accelcal the daemon's (user accelcal); the
    same tmpfiles.d run on upgrade gives it back to root."""
    root = fresh_root()
    try:
        with open(root / "etc" / "passwd", "a") as f:
            f.write("accelcal:x:990:990::/:/usr/sbin/nologin\n")
        with open(root / "etc" / "group", "a") as f:
            f.write("accelcal:x:990:\n")
        etc = root / "etc" / "accelcal"
        etc.mkdir()
        os.chown(etc, 990, 990)
        run(["systemd-sysusers", f"--root={root}", str(CONF / "sysusers.conf")])
        assert int(entry(root, "group", "accelcal")[2]) == 990, "the readers' group is kept"
        run(["systemd-tmpfiles", f"--root={root}", "--create", str(CONF / "tmpfiles.conf")])
        assert (etc.stat().st_uid, etc.stat().st_gid) == (0, 0)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to act as another user")
def test_the_daemon_user_can_write_the_store_directory_and_nothing_else_there():
    root = fresh_root()
    try:
        run(["systemd-sysusers", f"--root={root}", str(CONF / "sysusers.conf")])
        run(["systemd-tmpfiles", f"--root={root}", "--create", str(CONF / "tmpfiles.conf")])
        uid, gid = (int(v) for v in entry(root, "passwd", "accelcald")[2:4])
        etc = root / "etc" / "accelcal"
        (etc / "accelcald.conf").write_text("[accelcald]\n")

        def write_as_daemon(path):
            return run(["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups",
                        "sh", "-c", 'echo x > "$1" && mv "$1" "$1.renamed"', "sh", str(path)],
                       check=False)

        assert write_as_daemon(etc / "calibration" / ".calibration.conf.new").returncode == 0
        for target in (etc / "accelcald.conf", etc / "other.conf"):
            result = write_as_daemon(target)
            assert result.returncode != 0 and "Permission denied" in result.stderr, target
        assert (etc / "accelcald.conf").read_text() == "[accelcald]\n"
    finally:
        shutil.rmtree(root, ignore_errors=True)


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
def test_bus_policy_lets_only_root_and_accelcald_own_the_name(policy_bus):
    denied = request_name(policy_bus, as_nobody=True)
    assert denied.returncode != 0 and "AccessDenied" in denied.stderr, denied
    allowed = request_name(policy_bus, as_nobody=False)
    assert allowed.returncode == 0, allowed.stderr
