# SPDX-License-Identifier: LGPL-2.1-or-later
"""Helpers shared by the packaging tests: paths, running tools, parsing."""

import os
import re
import subprocess
from pathlib import Path

SOURCE_ROOT = Path(os.environ.get("ACCELCAL_SOURCE_ROOT", Path(__file__).resolve().parents[2]))
BUILD_ROOT = Path(os.environ.get("ACCELCAL_BUILD_ROOT", SOURCE_ROOT / "build"))

# The hardening budget DESIGN.md sets (lower is safer; iio-sensor-proxy: 8.0).
MAX_EXPOSURE = 2.0

BUS_NAME = "io.accelcal.Calibrator1"


def run(cmd, check=True, **kwargs):
    """Runs cmd, capturing text output; on failure the assertion shows it."""
    result = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    if check and result.returncode != 0:
        raise AssertionError(
            f"{' '.join(map(str, cmd))} exited {result.returncode}\n"
            f"stdout:\n{result.stdout}\nstderr:\n{result.stderr}")
    return result


def exposure(unit_path):
    """The overall exposure of a unit file, from systemd-analyze --offline."""
    result = run(["systemd-analyze", "security", "--offline=yes", "--no-pager", str(unit_path)],
                 check=False)
    match = re.search(r"Overall exposure level for \S+: ([0-9.]+)", result.stdout)
    assert match, f"no exposure score in:\n{result.stdout}\n{result.stderr}"
    return float(match.group(1)), result.stdout


def unit_settings(unit_path):
    """{(section, key): [values]} of a systemd unit file."""
    settings, section = {}, None
    for line in Path(unit_path).read_text().splitlines():
        line = line.strip()
        if not line or line[0] in "#;":
            continue
        if line.startswith("["):
            section = line.strip("[]")
            continue
        key, _, value = line.partition("=")
        settings.setdefault((section, key.strip()), []).append(value.strip())
    return settings


def verify_units(units, executables):
    """systemd-analyze verify on copies of units whose ExecStart= points at
    `executables` ({installed path: real path}), since the package is not
    installed on the machine running the test."""
    copies = []
    for unit in units:
        text = Path(unit).read_text()
        for installed, real in executables.items():
            text = text.replace(f"={installed}", f"={real}")
        copy = Path(os.environ.get("TMPDIR", "/tmp")) / f"verify-{os.getpid()}" / Path(unit).name
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(text)
        copies.append(copy)
    result = run(["systemd-analyze", "verify", "--man=no", *map(str, copies)], check=False)
    # verify prints problems on stderr even when it exits 0.
    problems = [line for line in (result.stderr + result.stdout).splitlines() if line.strip()]
    return result.returncode, problems
