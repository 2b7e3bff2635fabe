# SPDX-License-Identifier: LGPL-2.1-or-later
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from accelcal_bus import EmuClient  # noqa: E402
from daemon_fixtures import bus, client, daemon, emu, workdir  # noqa: E402,F401


@pytest.fixture(scope="module")
def truth():
    return EmuClient.truth()
