# SPDX-License-Identifier: LGPL-2.1-or-later
"""debian/control's Build-Depends can be installed for a cross build to the
boards' architectures (dpkg-buildpackage -a arm64 / -a armhf, with and
without the nocheck profile), as apt resolves them: every tool that runs on
the build machine must be a Multi-Arch: foreign package or say :native, the
libraries are the target's.  An Architecture: all package without
Multi-Arch: foreign (python3-pytest) is only installable as :native.

apt-get --simulate resolves against the package lists and installs nothing;
the architectures are those CI adds for the cross builds (scripts/deps/)."""

import subprocess

import pytest

from packaging_support import SOURCE_ROOT, run

ARCHITECTURES = ["arm64", "armhf"]


@pytest.mark.parametrize("profiles", [[], ["-P", "nocheck"]], ids=["check", "nocheck"])
@pytest.mark.parametrize("arch", ARCHITECTURES)
def test_build_depends_resolve_for_a_cross_build(arch, profiles):
    foreign = run(["dpkg", "--print-foreign-architectures"]).stdout.split()
    assert arch in foreign, f"dpkg --add-architecture {arch} (and apt-get update) first"
    result = subprocess.run(["apt-get", "--simulate", "build-dep", "-a", arch, *profiles,
                             str(SOURCE_ROOT)], capture_output=True, text=True,
                            env={"LC_ALL": "C", "PATH": "/usr/sbin:/usr/bin:/sbin:/bin"})
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr
