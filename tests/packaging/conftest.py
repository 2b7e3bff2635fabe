# SPDX-License-Identifier: LGPL-2.1-or-later
"""One dpkg-buildpackage run for every test of the .deb set in this pytest
session: test_package.py and test_client_package.py run together (the
packaging-deb test), and the build takes minutes on two cores."""
import os
import shutil
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def package_dir(tmp_path_factory):
    """The directory holding the built .debs and .changes.
    ACCELCAL_PACKAGE_DIR names one already built, to iterate on the checks
    without a rebuild (never in CI)."""
    prebuilt = os.environ.get("ACCELCAL_PACKAGE_DIR")
    if prebuilt:
        return Path(prebuilt)
    from test_package import build_package
    work = tmp_path_factory.mktemp("deb")
    build_package(work)
    keep_debs(work)
    return work


def keep_debs(work):
    """Leaves this run's .debs in the build tree's debs/ (or
    ACCELCAL_DEB_DIR), where the system suite installs them
    (tests/system/meson.build)."""
    out = os.environ.get("ACCELCAL_DEB_DIR") or os.environ.get("ACCELCAL_BUILD_ROOT")
    if not out:
        return
    out = Path(out) if "ACCELCAL_DEB_DIR" in os.environ else Path(out) / "debs"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    for deb in work.glob("*.deb"):
        shutil.copy2(deb, out)
