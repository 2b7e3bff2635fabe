# SPDX-License-Identifier: LGPL-2.1-or-later
"""The Debian packages of the daemon and the CLI: built by dpkg-buildpackage
from the tracked tree (what a clone has), their contents, conffiles and
maintainer scripts checked, the units verified and scored where the daemon's
package installs them, the split between daemon and CLI (files, relations),
and lintian clean of errors.

The build here runs with DEB_BUILD_OPTIONS=nocheck to stay within minutes
on two cores: the unit suite it would run is a CI suite of its own, and
debian/rules runs it in every normal package build."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from packaging_support import MAX_EXPOSURE, SOURCE_ROOT, exposure, run, verify_units

PACKAGE = "accelcal"
WIZARD = "calib-wizard"
UNIT_DIR = "lib/systemd/system"

REQUIRED = [
    "usr/sbin/accelcald",
    f"{UNIT_DIR}/accelcald.service",
    f"{UNIT_DIR}/accelcald.socket",
    "lib/udev/rules.d/60-accelcal.rules",
    "lib/udev/accelcal-iio-permissions",
    "usr/share/dbus-1/system.d/io.accelcal.Calibrator1.conf",
    "usr/share/dbus-1/system-services/io.accelcal.Calibrator1.service",
    "usr/share/dbus-1/interfaces/io.accelcal.Calibrator1.xml",
    "usr/share/polkit-1/actions/io.accelcal.Calibrator1.policy",
    "usr/lib/sysusers.d/accelcal.conf",
    "usr/lib/tmpfiles.d/accelcal.conf",
    "etc/accelcal/accelcald.conf",
    "usr/share/doc/accelcal/copyright",
    # dh_compress gzips documents over 4 KiB.
    re.compile(r"usr/share/doc/accelcal/configuration\.md(\.gz)?"),
    re.compile(r"usr/share/doc/accelcal/calibration\.md(\.gz)?"),
    re.compile(r"usr/share/doc/accelcal/dbus-api\.md(\.gz)?"),
    re.compile(r"usr/share/doc/accelcal/socket-protocol\.md(\.gz)?"),
]


def copy_tracked_tree(destination):
    """The files git tracks, as they are in the work tree: the package must
    build from what a fresh clone has, not from build leftovers."""
    listed = run(["git", "-C", str(SOURCE_ROOT), "ls-files", "-z"]).stdout.split("\0")
    for name in filter(None, listed):
        source = SOURCE_ROOT / name
        if not source.exists() and not source.is_symlink():
            continue  # deleted in the work tree, not yet in git
        target = destination / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(source, target, follow_symlinks=False)


def build_package(work):
    tree = work / PACKAGE
    copy_tracked_tree(tree)
    env = dict(os.environ, DEB_BUILD_OPTIONS=f"nocheck parallel={os.cpu_count() or 2}")
    env.pop("MAKEFLAGS", None)
    log = work / "build.log"
    with open(log, "w") as out:
        code = subprocess.run(["dpkg-buildpackage", "-us", "-uc", "-b"], cwd=tree, env=env,
                              stdout=out, stderr=subprocess.STDOUT).returncode
    if code != 0:
        pytest.fail(f"dpkg-buildpackage failed ({code}):\n" + log.read_text()[-6000:])


# A compiler's or linker's warning in a build log, once colours are gone:
# "../daemon/x.cpp:12:3: warning: ...", "/usr/bin/ld: warning: ...".
ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
BUILD_WARNING = re.compile(r"^(?:\S+:\d+(?::\d+)?|\S*\bld(?:\.\w+)?): warning: .*$", re.M)


def build_warnings(log_text):
    return BUILD_WARNING.findall(ANSI_ESCAPE.sub("", log_text))


def test_the_warning_scan_sees_what_gcc_and_ld_print():
    colored = ("\x1b[01m\x1b[K../daemon/fit/fit.cpp:12:3:\x1b[m\x1b[K \x1b[01;35m\x1b[Kwarning: "
               "\x1b[m\x1b[Kunused variable 'x' [\x1b[01;35m\x1b[K-Wunused-variable\x1b[m\x1b[K]\n")
    linker = "/usr/bin/ld: warning: libfoo.so.1, needed by bar, not found\n"
    meson_note = "../meson.build:20: WARNING: Consider using the built-in option\n"
    found = build_warnings(colored + linker + meson_note + "[3/142] c++ -Wall -c x.cpp\n")
    assert found == ["../daemon/fit/fit.cpp:12:3: warning: unused variable 'x' [-Wunused-variable]",
                     "/usr/bin/ld: warning: libfoo.so.1, needed by bar, not found"]


def test_the_package_build_prints_no_compiler_warning(package_dir):
    """CI's only optimized build of the product is this one (-O2 with
    Debian's hardening flags, file by file), and debian/rules turns
    -Werror off for distributions' newer compilers: so here a warning fails,
    as -Werror does in upstream's other builds."""
    log = package_dir / "build.log"
    assert log.is_file(), f"no build log in {package_dir}"
    warnings = build_warnings(log.read_text(errors="replace"))
    assert not warnings, "the package build warned:\n" + "\n".join(warnings[:40])


@pytest.fixture(scope="module")
def built(package_dir, tmp_path_factory):
    work = package_dir
    unpacked = tmp_path_factory.mktemp("unpacked")
    changes = sorted(work.glob(f"{PACKAGE}_*.changes"))
    built = {"changes": changes[0]}
    for name, key in ((PACKAGE, ""), (WIZARD, "wizard_")):
        debs = sorted(work.glob(f"{name}_*.deb"))
        assert len(debs) == 1, debs
        root = unpacked / name / "root"
        root.mkdir(parents=True)
        run(["dpkg-deb", "-x", str(debs[0]), str(root)])
        control = unpacked / name / "control"
        run(["dpkg-deb", "-e", str(debs[0]), str(control)])
        built.update({key + "deb": debs[0], key + "root": root, key + "control": control})
    return built


def package_files(built, key=""):
    listing = run(["dpkg-deb", "-c", str(built[key + "deb"])]).stdout
    return {line.split()[-1].removeprefix("./").rstrip("/") for line in listing.splitlines()
            if not line.startswith("d")} | {
        line.split()[-3].removeprefix("./") for line in listing.splitlines() if " -> " in line}


def test_package_contains_the_system_integration(built):
    files = package_files(built)
    missing = [str(path) for path in REQUIRED
               if not (any(map(path.fullmatch, files)) if isinstance(path, re.Pattern)
                       else path in files)]
    assert not missing, f"missing from the package: {missing}\n" + "\n".join(sorted(files))


def test_package_ships_the_man_pages_in_the_tree(built):
    files = {"": package_files(built), "wizard_": package_files(built, "wizard_")}
    tracked = run(["git", "-C", str(SOURCE_ROOT), "ls-files", "docs/man"]).stdout.split()
    # Section 3 (libaccelcal) is libaccelcal-dev's: test_client_package.py.
    pages = [Path(p) for p in tracked if re.fullmatch(r".*\.[124-8]", p)]
    assert pages, "no man pages in docs/man"
    for page in pages:
        section = page.suffix[1:]
        # Section 1 is the CLI's, in its package; the rest the daemon's.
        key = "wizard_" if section == "1" else ""
        assert f"usr/share/man/man{section}/{page.name}.gz" in files[key], page.name
        other = "" if key else "wizard_"
        assert f"usr/share/man/man{section}/{page.name}.gz" not in files[other], page.name


def control_fields(control_dir):
    fields, key = {}, None
    for line in (control_dir / "control").read_text().splitlines():
        if line[:1].isspace() and key:
            fields[key] += " " + line.strip()
        elif ":" in line:
            key, _, value = line.partition(":")
            fields[key] = value.strip()
    return fields


def test_the_daemon_and_the_cli_are_split(built):
    """accelcal: the daemon and its system integration; calib-wizard: the
    CLI, its man page and completion.  Each recommends the other: the CLI's
    offline fit and check need no daemon, and an upgrade from the package
    that held both keeps the CLI (apt installs new Recommends)."""
    daemon, wizard = package_files(built), package_files(built, "wizard_")
    cli = {"usr/bin/calib-wizard", "usr/share/man/man1/calib-wizard.1.gz",
           "usr/share/bash-completion/completions/calib-wizard"}
    assert cli <= wizard, wizard
    assert not cli & daemon and not [f for f in daemon if f.startswith("usr/bin/")], daemon
    assert not [f for f in wizard if f.startswith(("usr/sbin", "lib/", "etc/", "usr/share/dbus-1",
                                                   "usr/share/polkit-1", "usr/lib/"))], wizard
    assert not (built["wizard_control"] / "conffiles").exists()
    ours, theirs = control_fields(built["control"]), control_fields(built["wizard_control"])
    assert "calib-wizard" in ours["Recommends"].replace(",", " ").split(), ours
    assert "accelcal" in theirs["Recommends"].replace(",", " ").split(), theirs
    # The daemon is recommended, not needed; the client library's code is
    # linked in (lib/meson.build), so the package needs neither.
    depends = {d.strip().split()[0] for d in theirs["Depends"].split(",") if d.strip()}
    assert not depends & {"accelcal", "libaccelcal0"}, theirs
    version = ours["Version"]
    # The files moved out of accelcal: Breaks + Replaces on the versions
    # that held them, not on this one.
    for relation in ("Breaks", "Replaces"):
        match = re.fullmatch(r"accelcal \(<< ([^)]+)\)", theirs[relation])
        assert match, theirs
        assert run(["dpkg", "--compare-versions", version, "ge", match.group(1)],
                   check=False).returncode == 0, (version, match.group(1))
        assert run(["dpkg", "--compare-versions", "0.1.0", "lt", match.group(1)],
                   check=False).returncode == 0, match.group(1)


def test_package_ships_no_calibration_and_no_build_leftovers(built):
    files = package_files(built)
    assert "etc/accelcal/calibration.conf" not in files
    leftovers = [f for f in files if f.startswith(("usr/include", "usr/lib/x86_64-linux-gnu"))
                 or f.endswith((".a", ".o"))]
    assert not leftovers, leftovers


def test_only_the_settings_file_is_a_conffile(built):
    conffiles = (built["control"] / "conffiles").read_text().split()
    assert conffiles == ["/etc/accelcal/accelcald.conf"], conffiles


def test_maintainer_scripts_set_the_system_up_the_debian_way(built):
    postinst = (built["control"] / "postinst").read_text()
    postrm = (built["control"] / "postrm").read_text()
    assert "systemd-sysusers" in postinst, "dh_installsysusers snippet missing"
    assert "systemd-tmpfiles" in postinst, "dh_installtmpfiles snippet missing"
    assert re.search(r"deb-systemd-helper .*accelcald\.socket", postinst), \
        "accelcald.socket is not enabled"
    # The service needs the sensor to become ready: never started on a fresh
    # install (udev starts it), only restarted after an upgrade if running.
    starts = [l for l in postinst.splitlines() if "deb-systemd-invoke" in l and "start" in l]
    assert all("accelcald.service" not in l or "try-restart" in l for l in starts), starts
    assert any("accelcald.socket" in l for l in starts), starts
    # The socket is never restarted by an upgrade, alone or beside the
    # service: systemd may refuse to start it again while the service runs,
    # and left it inactive in the system rig (test_upgrade), depending on
    # timing (debian/rules: --no-also).
    assert not any("accelcald.socket" in l and "restart" in l
                   for l in postinst.splitlines()), postinst
    preinst = built["control"] / "preinst"
    assert not preinst.exists() or "accelcald.socket" not in preinst.read_text()
    prerm = (built["control"] / "prerm").read_text()
    assert "stop accelcald.service" in prerm
    purge = postrm[postrm.index('"$1" = "purge"'):]
    assert "store=/etc/accelcal/calibration" in purge, purge
    for name in ('"$store"/calibration.conf', '"$store"/history.*.conf'):
        assert name in purge, f"{name} not removed on purge"
    # The store's move from /etc/accelcal/calibration.conf comes before
    # #DEBHELPER#'s restart of the service on the new path.
    assert postinst.index("migrate_store\n") < postinst.index("deb-systemd-invoke"), postinst


def test_the_permission_helper_is_executable(built):
    listing = run(["dpkg-deb", "-c", str(built["deb"])]).stdout
    line = next(l for l in listing.splitlines() if l.endswith("/lib/udev/accelcal-iio-permissions"))
    assert line.startswith("-rwxr-xr-x root/root"), line


def test_control_names_a_real_maintainer():
    control = (SOURCE_ROOT / "debian" / "control").read_text()
    maintainer = re.search(r"^Maintainer: (.+)$", control, re.M).group(1)
    assert re.fullmatch(r"[^<>]+ <[^@<>\s]+@[^@<>\s]+\.[a-z]+>", maintainer), maintainer
    assert not re.search(r"example\.(org|com|net)|invalid|localhost|placeholder|TODO",
                         maintainer, re.I), maintainer


def copyright_stanzas():
    text = (SOURCE_ROOT / "debian" / "copyright").read_text()
    stanzas = []
    for block in text.split("\n\n"):
        fields = dict(re.findall(r"^(Files|License): (.+)$", block, re.M))
        if "Files" in fields:
            stanzas.append((fields["Files"].split(), fields["License"].strip()))
    return stanzas


def test_copyright_gives_every_tracked_file_its_spdx_licence():
    """The last matching Files: stanza wins (DEP-5); its licence must be the
    one the file's SPDX line states."""
    import fnmatch
    spdx = {"LGPL-2.1-or-later": "LGPL-2.1+", "GPL-2.0-only": "GPL-2.0-only"}
    stanzas = copyright_stanzas()
    wrong = []
    for name in run(["git", "-C", str(SOURCE_ROOT), "ls-files"]).stdout.split():
        path = SOURCE_ROOT / name
        if not path.is_file():
            continue
        head = path.read_bytes()[:400].decode(errors="replace")
        found = re.search(r"SPDX-License-Identifier: ([\w.+-]+)", head)
        if not found:
            continue
        licence = None
        for patterns, stanza_licence in stanzas:
            if any(fnmatch.fnmatchcase(name, p) for p in patterns):
                licence = stanza_licence
        if licence != spdx.get(found.group(1), found.group(1)):
            wrong.append((name, found.group(1), licence))
    assert not wrong, wrong


def test_shipped_units_verify(built):
    root = built["root"]
    code, problems = verify_units(
        [root / UNIT_DIR / "accelcald.service", root / UNIT_DIR / "accelcald.socket"],
        {"/usr/sbin/accelcald": str(root / "usr/sbin/accelcald")})
    assert code == 0 and not problems, "\n".join(problems)


def test_shipped_service_exposure_is_at_most_two(built):
    score, report = exposure(built["root"] / UNIT_DIR / "accelcald.service")
    print(f"exposure of the packaged accelcald.service: {score}")
    assert score <= MAX_EXPOSURE, report


def test_shipped_xml_is_valid(built):
    root = built["root"]
    run(["xmllint", "--noout", str(root / "usr/share/dbus-1/system.d/io.accelcal.Calibrator1.conf")])
    run(["xmllint", "--noout", "--dtdvalid", "/usr/share/polkit-1/policyconfig-1.dtd",
         str(root / "usr/share/polkit-1/actions/io.accelcal.Calibrator1.policy")])
    run(["xmllint", "--noout",
         str(root / "usr/share/dbus-1/interfaces/io.accelcal.Calibrator1.xml")])


def test_shipped_programs_run(built):
    root = built["root"]
    version = run([str(root / "usr/sbin/accelcald"), "--version"]).stdout
    assert re.search(r"\d+\.\d+\.\d+", version), version
    run([str(built["wizard_root"] / "usr/bin/calib-wizard"), "--help"])


def test_lintian_reports_no_errors(built):
    result = run(["lintian", "--fail-on", "error", "--display-info", "--no-tag-display-limit",
                  str(built["changes"])], check=False)
    print(result.stdout)
    errors = [line for line in result.stdout.splitlines() if line.startswith("E:")]
    assert result.returncode == 0 and not errors, result.stdout + result.stderr
