# SPDX-License-Identifier: LGPL-2.1-or-later
"""pytest fixtures for the tests that drive one accelcald per module on a
private bus (tests/bus, tests/reliability).  A test module imports the ones
it uses; a module may define its own `workdir` to put the daemon elsewhere,
or its own `daemon` (with other options) over `running_daemon`."""
import contextlib
import os
import tempfile

import pytest

from accelcal_bus import Accelcald, Client, EmuClient, PrivateBus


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


@contextlib.contextmanager
def running_daemon(bus, workdir, **options):
    """accelcald (Accelcald's `options`) in workdir/daemon until the block
    ends; then the end of its log is printed, for a failure's log."""
    d = Accelcald(bus, os.path.join(workdir, "daemon"), **options)
    os.makedirs(d.directory, exist_ok=True)
    with d:
        yield d
    print(d.log_text()[-20000:])  # the end of the story


def seed_store(workdir, text):
    """The calibration store running_daemon(bus, workdir) starts with."""
    store = os.path.join(workdir, "daemon", "store")
    os.makedirs(store, exist_ok=True)
    with open(os.path.join(store, "calibration.conf"), "w") as f:
        f.write(text)


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    with running_daemon(bus, workdir) as d:
        yield d


@pytest.fixture
def emu():
    """The emulated sensor, back to normal, still and flat after each test."""
    with EmuClient() as e:
        e.normal()
        e.still()
        e.orient(0, 0, 1)
        yield e
        e.normal()
        e.still()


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
