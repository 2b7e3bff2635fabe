# SPDX-License-Identifier: LGPL-2.1-or-later
"""The package build's tests are self-contained (issue 15).

dpkg-buildpackage runs debian/rules' selection of the unit suite; a source
package has nothing outside its tree, so no test in that selection may read
../shared (the recorded real data).  Those tests are suite real-data, which
CI runs by that name; debian/rules also leaves it out explicitly, so that a
test put in both suites cannot slip into the package build.

Checked on this build tree: the selection is taken from debian/rules itself
and run with ../shared hidden, as in a source package's build."""

import os
import re
import shlex
import subprocess

import pytest

from packaging_support import BUILD_ROOT, SOURCE_ROOT, run

SHARED = (SOURCE_ROOT / ".." / "shared").resolve()


def rules_selection():
    """The suite options of the `meson test` that debian/rules runs."""
    rules = (SOURCE_ROOT / "debian" / "rules").read_text().replace("\\\n", " ")
    commands = [line for line in rules.splitlines() if re.match(r"\s*meson test\b", line)]
    assert len(commands) == 1, commands
    words = shlex.split(commands[0])
    selection = []
    for i, word in enumerate(words):
        if word in ("--suite", "--no-suite"):
            selection += [word, words[i + 1]]
    return selection


def listed(*selection):
    out = run(["meson", "test", "-C", str(BUILD_ROOT), "--no-rebuild", "--list", *selection])
    return {line.strip() for line in out.stdout.splitlines() if line.strip()}


def test_the_package_build_leaves_out_the_real_data_suite():
    selection = rules_selection()
    assert selection[:2] == ["--suite", "unit"], selection
    assert ["--no-suite", "real-data"] == selection[2:4], selection
    real = listed("--suite", "real-data")
    assert any("capture-real-data" in name for name in real), real
    names = lambda tests: {t.split(" / ", 1)[-1] for t in tests}  # noqa: E731
    assert not (names(listed(*selection)) & names(real))


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root for a mount namespace")
def test_the_package_build_tests_pass_without_shared():
    """What a source package's build runs, passing with ../shared absent (an
    empty directory over it when this tree has one)."""
    hide = f'mount -t tmpfs tmpfs "{SHARED}"; ' if SHARED.is_dir() else ""
    command = ("meson test -C {} --no-rebuild --print-errorlogs --num-processes 2 {}".format(
        shlex.quote(str(BUILD_ROOT)), " ".join(map(shlex.quote, rules_selection()))))
    result = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c",
                             hide + "exec " + command],
                            capture_output=True, text=True, timeout=1200)
    assert result.returncode == 0, result.stdout[-8000:] + result.stderr[-2000:]
    assert re.search(r"^Ok:\s+[1-9]", result.stdout, re.M), result.stdout[-2000:]
