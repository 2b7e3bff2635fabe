# SPDX-License-Identifier: LGPL-2.1-or-later
"""The client packages libaccelcal0, libaccelcal-dev and python3-accelcal:
built with the rest by dpkg-buildpackage from the tracked tree, their
contents, soname and exported symbols checked against the symbols file,
lintian clean of errors and warnings, then installed with dpkg, and an
application built against the installed -dev package with pkg-config only
and run against a real stream server, as is the Python example on the
installed module.  The packages are removed again at the end."""

import os
import re
import subprocess
import time
from pathlib import Path

import pytest

from packaging_support import BUILD_ROOT, MAX_EXPOSURE, SOURCE_ROOT, exposure, run, verify_units

MULTIARCH = run(["dpkg-architecture", "-qDEB_HOST_MULTIARCH"]).stdout.strip()
LIBDIR = f"usr/lib/{MULTIARCH}"
CLIENT_PACKAGES = ["libaccelcal0", "libaccelcal-dev", "python3-accelcal"]
CONTENTS = {
    "libaccelcal0": [f"{LIBDIR}/libaccelcal.so.0", f"{LIBDIR}/libaccelcal.so.0.3.0"],
    "libaccelcal-dev": ["usr/include/accelcal/client.h", "usr/include/accelcal/wire.h",
                        f"{LIBDIR}/libaccelcal.so",
                        f"{LIBDIR}/pkgconfig/accelcal.pc", "usr/share/man/man3/libaccelcal.3.gz",
                        "usr/share/doc/libaccelcal-dev/examples/accel_client.c",
                        "usr/share/doc/libaccelcal-dev/examples/imu_client.c"],
    "python3-accelcal": ["usr/lib/python3/dist-packages/accelcal/__init__.py",
                         "usr/lib/python3/dist-packages/accelcal/_protocol.py",
                         "usr/lib/python3/dist-packages/accelcal/py.typed",
                         "usr/share/doc/python3-accelcal/examples/accel_client.py",
                         "usr/share/doc/python3-accelcal/examples/imu_client.py"],
    "accelcal": ["usr/share/doc/accelcal/examples/accelcal-tcp.socket",
                 "usr/share/doc/accelcal/examples/accelcal-tcp.service", "usr/sbin/accelcald"],
    "calib-wizard": ["usr/bin/calib-wizard"],
}


@pytest.fixture(scope="module")
def debs(package_dir):
    work = package_dir
    found = {}
    for name in CLIENT_PACKAGES + ["accelcal", "calib-wizard"]:
        matches = sorted(work.glob(f"{name}_*.deb"))
        assert len(matches) == 1, (name, matches)
        found[name] = matches[0]
    return found


def contents(deb):
    listing = run(["dpkg-deb", "-c", str(deb)]).stdout
    return {line.split()[5].removeprefix("./").rstrip("/") for line in listing.splitlines()}


def test_each_package_has_its_files_and_only_its_own(debs):
    files = {name: contents(deb) for name, deb in debs.items()}
    for name, wanted in CONTENTS.items():
        missing = [f for f in wanted if f not in files[name]]
        assert not missing, f"{name} lacks {missing}:\n" + "\n".join(sorted(files[name]))
    assert not [f for f in files["accelcal"] if "accelcal.so" in f or "dist-packages" in f
                or f.startswith("usr/include")]
    assert not [f for f in files["libaccelcal0"] if f.startswith(("usr/include", "usr/bin"))]
    for name in CLIENT_PACKAGES:
        assert not [f for f in files[name] if "calib-wizard" in f or "accelcald" in f], name


def test_soname_and_exports_match_the_symbols_file(debs, tmp_path):
    run(["dpkg-deb", "-x", str(debs["libaccelcal0"]), str(tmp_path)])
    library = tmp_path / LIBDIR / "libaccelcal.so.0.3.0"
    dynamic = run(["readelf", "-d", "-W", str(library)]).stdout
    assert "Library soname: [libaccelcal.so.0]" in dynamic
    exported = set()
    for line in run(["objdump", "-T", str(library)]).stdout.splitlines():
        fields = line.split()
        if len(fields) >= 7 and fields[3] == ".text":
            # "(LIBACCELCAL_0)": a version kept for programs linked before (not the default).
            exported.add(f"{fields[-1]}@{fields[-2].strip('()')}")
    listed = {line.split()[0] for line in
              (SOURCE_ROOT / "debian/libaccelcal0.symbols").read_text().splitlines()
              if line.startswith(" ") and "accelcal_" in line}
    assert exported == listed
    # The API of 0.1.0, then what later versions added, each in its node.
    assert all(re.fullmatch(r"accelcal_\w+@LIBACCELCAL_0(\.[0-9]+)?", s) for s in exported)
    assert {s for s in exported if s.endswith("@LIBACCELCAL_0.2")} == {
        "accelcal_strerror@LIBACCELCAL_0.2", "accelcal_client_set_message_callback@LIBACCELCAL_0.2",
        "accelcal_client_set_gyro@LIBACCELCAL_0.2"}
    # 0.3: the gyro uncorrected, and accelcal_client_read of the longer struct
    # (its LIBACCELCAL_0 version stays, for programs linked before).
    assert {s for s in exported if s.endswith("@LIBACCELCAL_0.3")} == {
        "accelcal_client_read@LIBACCELCAL_0.3", "accelcal_client_set_gyro_raw@LIBACCELCAL_0.3"}
    assert "accelcal_client_read@LIBACCELCAL_0" in exported
    # The symbols file is what dpkg-gensymbols saw: no "new symbols" noted.
    control = tmp_path / "control"
    run(["dpkg-deb", "-e", str(debs["libaccelcal0"]), str(control)])
    assert (control / "symbols").read_text().split("\n", 1)[0] == \
        "libaccelcal.so.0 libaccelcal0 #MINVER#"


def test_lintian_is_clean(debs):
    result = run(["lintian", "--display-info", "--no-tag-display-limit",
                  *[str(debs[name]) for name in CLIENT_PACKAGES]], check=False)
    print(result.stdout)
    problems = [line for line in result.stdout.splitlines() if line.startswith(("E:", "W:"))]
    assert not problems, result.stdout + result.stderr


@pytest.fixture
def installed(debs):
    run(["dpkg", "-i", *[str(debs[name]) for name in CLIENT_PACKAGES]])
    yield
    run(["dpkg", "--purge", *CLIENT_PACKAGES])


@pytest.fixture
def server(tmp_path):
    path = tmp_path / "readings.sock"
    harness = subprocess.Popen([str(BUILD_ROOT / "tests/stream/stream-harness"), "--socket",
                                str(path), "--rate", "500", "--device", "mpu6050"],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert harness.stdout.readline().startswith("ready ")
    harness.stdin.write("start\n")
    harness.stdin.flush()
    assert harness.stdout.readline().strip() == "ok"
    yield str(path)
    harness.stdin.close()
    harness.wait(timeout=10)


def rows(output, count):
    lines = output.splitlines()
    assert len(lines) == count, output
    seqs = [int(line.split()[0]) for line in lines]
    assert seqs == list(range(seqs[0], seqs[0] + count))
    return lines


def test_an_application_builds_against_the_installed_package(installed, server, tmp_path):
    flags = run(["pkg-config", "--cflags", "--libs", "accelcal"]).stdout.split()
    assert "-laccelcal" in flags
    example = Path("/usr/share/doc/libaccelcal-dev/examples/accel_client.c")
    program = tmp_path / "accel_client"
    # Only what pkg-config says: no path into the source or build tree.
    run(["cc", "-std=c11", "-Wall", "-Werror", "-o", str(program), str(example), *flags])
    env = dict(os.environ, ACCELCAL_SOCKET=server)
    rows(run([str(program), "10"], env=env, timeout=60).stdout, 10)
    linked = re.search(r"libaccelcal\.so\.0 => (\S+)", run(["ldd", str(program)]).stdout)
    assert linked and os.path.realpath(linked.group(1)) == \
        os.path.realpath(f"/{LIBDIR}/libaccelcal.so.0.3.0")


def test_the_python_example_runs_on_the_installed_module(installed, server):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(ACCELCAL_SOCKET=server, PYTHONDONTWRITEBYTECODE="1")
    example = "/usr/share/doc/python3-accelcal/examples/accel_client.py"
    started = time.monotonic()
    rows(run(["/usr/bin/python3", "-I", example, "5"], env=env, timeout=60,
             cwd="/").stdout, 5)
    assert time.monotonic() - started < 60
    where = run(["/usr/bin/python3", "-I", "-c", "import accelcal; print(accelcal.__file__)"],
                cwd="/").stdout.strip()
    assert where == "/usr/lib/python3/dist-packages/accelcal/__init__.py"


def test_the_tcp_relay_units_verify_and_are_hardened():
    """conf/accelcal-tcp.{socket,service}, shipped as examples: valid units,
    the relay at least as confined as accelcald, and the warning there."""
    units = [SOURCE_ROOT / "conf/accelcal-tcp.socket", SOURCE_ROOT / "conf/accelcal-tcp.service"]
    code, problems = verify_units(units, {})
    assert code == 0 and not problems, problems
    score, report = exposure(units[1])
    assert score <= MAX_EXPOSURE, report
    assert "unauthenticated" in units[0].read_text()
