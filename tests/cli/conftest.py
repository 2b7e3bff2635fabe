# SPDX-License-Identifier: LGPL-2.1-or-later
import os
import sys

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import harness  # noqa: E402


@pytest.fixture(scope="module")
def setup():
    """accelcald on a private bus for a module's tests, the board at rest:
    (bus, daemon, truth, directory).  A module with more to set up defines
    its own."""
    with harness.daemon_on_private_bus() as setup:
        yield setup
