# SPDX-License-Identifier: LGPL-2.1-or-later
"""The fixture the emulator's pytest files share."""

import pytest

from emu_client import EmuClient


@pytest.fixture
def emu():
    """The emulator's control socket; the board flat, still and normal at
    the start, a fresh tree (restore) at the end."""
    with EmuClient() as client:
        client.command("orient 0 0 1")
        client.command("still")
        client.command("normal")
        yield client
        client.command("restore")
