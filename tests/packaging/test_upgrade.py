# SPDX-License-Identifier: LGPL-2.1-or-later
"""The upgrade path of the package's maintainer scripts (issue 15): a
calibration at the old path, /etc/accelcal/calibration.conf, next to
accelcald.conf in a directory that belonged to the old user accelcal, is
moved into the store directory /etc/accelcal/calibration/ (user
accelcald's), and /etc/accelcal goes back to root.

debian/accelcal.postinst and .postrm run for real, as dpkg runs them
(`postinst configure OLD-VERSION`, `postrm purge`), in a private mount
namespace whose /etc is a scratch copy of the user database plus the old
layout, and whose /usr/lib/{sysusers,tmpfiles}.d hold the package's files
(so systemd-sysusers and systemd-tmpfiles act on the copy, never on this
machine).  /run is empty there, so the udev re-trigger is skipped."""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from packaging_support import SOURCE_ROOT

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="needs root for mount namespaces")

OLD_USER = 990  # the user accelcal of an earlier version
CALIBRATION = "[calibration]\nformat = accelcal-calibration/1\nid = 0123456789abcdef\n"


def scratch_etc(old_store=True, new_store=None):
    etc = Path(tempfile.mkdtemp(prefix="accelcal-etc-"))
    etc.chmod(0o755)
    for name in ("passwd", "group", "shadow", "gshadow", "nsswitch.conf"):
        if Path("/etc", name).exists():
            shutil.copy(Path("/etc", name), etc / name)
    with open(etc / "passwd", "a") as f:
        f.write(f"accelcal:x:{OLD_USER}:{OLD_USER}:accelcal:/:/usr/sbin/nologin\n")
    with open(etc / "group", "a") as f:
        f.write(f"accelcal:x:{OLD_USER}:\n")
    conf = etc / "accelcal"
    conf.mkdir()
    (conf / "accelcald.conf").write_text("# settings\n")
    os.chown(conf, OLD_USER, OLD_USER)
    if old_store:
        (conf / "calibration.conf").write_text(CALIBRATION)
        os.chown(conf / "calibration.conf", OLD_USER, OLD_USER)
    if new_store is not None:
        (conf / "calibration").mkdir()
        (conf / "calibration" / "calibration.conf").write_text(new_store)
    return etc


def maintainer_script(etc, script, *args):
    """Runs debian/accelcal.SCRIPT ARGS with `etc` as /etc."""
    setup = (
        'set -e\n'
        'mount --bind "$ETC" /etc\n'
        'mount -t tmpfs tmpfs /run\n'
        'for d in sysusers tmpfiles; do mount -t tmpfs tmpfs /usr/lib/$d.d; done\n'
        'cp "$SRC/conf/sysusers.conf" /usr/lib/sysusers.d/accelcal.conf\n'
        'cp "$SRC/conf/tmpfiles.conf" /usr/lib/tmpfiles.d/accelcal.conf\n'
        'script=$1; shift\n'
        'exec sh "$SRC/debian/accelcal.$script" "$@"\n')
    return subprocess.run(
        ["unshare", "--mount", "--propagation", "private", "sh", "-c", setup, "sh", script,
         *args], env=dict(os.environ, ETC=str(etc), SRC=str(SOURCE_ROOT)),
        capture_output=True, text=True, timeout=120)


def uid_of(etc, user):
    for line in (etc / "passwd").read_text().splitlines():
        fields = line.split(":")
        if fields[0] == user:
            return int(fields[2])
    raise AssertionError(f"no user {user}")


def test_upgrade_moves_the_calibration_into_the_store_directory():
    etc = scratch_etc()
    try:
        result = maintainer_script(etc, "postinst", "configure", "0.1.0")
        assert result.returncode == 0, result.stderr
        assert "moved the calibration" in result.stdout
        conf = etc / "accelcal"
        store = conf / "calibration" / "calibration.conf"
        assert store.read_text() == CALIBRATION
        assert not (conf / "calibration.conf").exists()
        daemon = uid_of(etc, "accelcald")
        assert store.stat().st_uid == daemon
        assert (conf / "calibration").stat().st_uid == daemon
        assert (conf.stat().st_uid, conf.stat().st_gid) == (0, 0), "/etc/accelcal left to accelcal"
        assert (conf / "accelcald.conf").read_text() == "# settings\n"

        # dpkg --configure again (an interrupted upgrade resumed): nothing moves.
        again = maintainer_script(etc, "postinst", "configure", "0.1.0")
        assert again.returncode == 0 and "moved" not in again.stdout, again
        assert store.read_text() == CALIBRATION

        # Purge removes the store, its history, their torn temporaries, the
        # directory and /etc/accelcal's leftovers (the conffile is dpkg's to
        # remove); a file of the administrator's keeps its directory.
        history = "history.5f0e3b1c8a9d4e27b6c1d2a3f4e5b6c7.conf"
        for name in (".calibration.conf.0123456789abcdef", history,
                     f".{history}.0123456789abcdef"):
            (conf / "calibration" / name).write_text("torn")
        (conf / "calibration" / "notes.txt").write_text("the administrator's\n")
        purged = maintainer_script(etc, "postrm", "purge")
        assert purged.returncode == 0, purged.stderr
        assert sorted(p.name for p in (conf / "calibration").iterdir()) == ["notes.txt"]
        (conf / "calibration" / "notes.txt").unlink()
        purged = maintainer_script(etc, "postrm", "purge")
        assert purged.returncode == 0, purged.stderr
        assert not (conf / "calibration").exists()
        assert sorted(p.name for p in conf.iterdir()) == ["accelcald.conf"]
    finally:
        shutil.rmtree(etc, ignore_errors=True)


def test_upgrade_never_overwrites_a_calibration_at_the_new_path():
    etc = scratch_etc(new_store="newer\n")
    try:
        result = maintainer_script(etc, "postinst", "configure", "0.1.0")
        assert result.returncode == 0, result.stderr
        assert "is not moved over it" in result.stderr
        conf = etc / "accelcal"
        assert (conf / "calibration" / "calibration.conf").read_text() == "newer\n"
        assert (conf / "calibration.conf").read_text() == CALIBRATION
    finally:
        shutil.rmtree(etc, ignore_errors=True)


def test_fresh_install_moves_nothing():
    etc = scratch_etc(old_store=False)
    try:
        result = maintainer_script(etc, "postinst", "configure", "")
        assert result.returncode == 0, result.stderr
        assert result.stdout == "" and result.stderr == "", result
        assert not (etc / "accelcal" / "calibration").exists(), \
            "the directory is tmpfiles.d's (the #DEBHELPER# snippet) to make"
    finally:
        shutil.rmtree(etc, ignore_errors=True)


def test_each_maintainer_script_has_one_debhelper_marker_on_its_own_line():
    """debhelper replaces the marker wherever it stands, a comment included:
    one in a comment put its snippets (the restart) before the store's move
    and left postinst a shell syntax error."""
    for script in sorted((SOURCE_ROOT / "debian").glob("accelcal.*")):
        if script.suffix not in (".postinst", ".postrm", ".preinst", ".prerm"):
            continue
        text = script.read_text()
        assert text.count("#DEBHELPER#") == 1, script.name
        assert "\n#DEBHELPER#\n" in text, script.name
        subprocess.run(["sh", "-n", str(script)], check=True)
