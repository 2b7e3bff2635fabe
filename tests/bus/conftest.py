# SPDX-License-Identifier: LGPL-2.1-or-later
import os
import sys
import tempfile

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from accelcal_bus import Accelcald, Client, EmuClient, PrivateBus  # noqa: E402


@pytest.fixture(scope="module")
def workdir():
    # Not pytest's tmp_path: its parents are private to root, and 'nobody'
    # must reach the bus socket.
    with tempfile.TemporaryDirectory(prefix="accelcal-bus-test.") as d:
        os.chmod(d, 0o755)
        yield d


@pytest.fixture(scope="module")
def bus(workdir):
    with PrivateBus(workdir) as b:
        yield b


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    d = Accelcald(bus, os.path.join(workdir, "daemon"))
    os.makedirs(d.directory, exist_ok=True)
    with d:
        yield d
    print(d.log_text())


@pytest.fixture
def emu():
    with EmuClient() as e:
        e.normal()
        e.still()
        e.orient(0, 0, 1)
        yield e
        e.normal()
        e.still()


@pytest.fixture(scope="module")
def truth():
    return EmuClient.truth()


@pytest.fixture
def client(daemon, bus):
    """A client of the module's daemon; a session it left open is cancelled."""
    c = Client(bus.address)
    yield c
    try:
        if c.wizard_property("Owner") == c.unique_name():
            c.wizard.Cancel()
    finally:
        c.close()
