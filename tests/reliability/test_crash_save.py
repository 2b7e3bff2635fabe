# SPDX-License-Identifier: LGPL-2.1-or-later
"""Crash consistency of Save at the daemon level: calibrations are saved
over D-Bus in a loop and accelcald is killed with SIGKILL at a random moment
around each Save (before the call reaches it, while it writes, fsyncs and
renames, after it replied).  After every kill the store must hold the old
calibration byte for byte or the new one exactly as Fit() returned it,
valid for accelcald's own parser and validator (store-check); a Save whose
reply arrived before the kill must be the new one (durability); the
restarted daemon must load it as valid and apply it.

RELIABILITY_CRASH_ITERATIONS sets the number of kills (CI: a few; the
recorded run in docs/reliability.md: scripts/crash-save-run.sh, >= 1000).
RELIABILITY_CRASH_REPORT names a JSON file for the figures."""

import json
import os
import random
import signal
import tempfile
import time

import pytest
from gi.repository import GLib

from reliability import (Accelcald, Client, EmuClient, PrivateBus, calibrate,
                         restart_calibrated, store_check)

ITERATIONS = int(os.environ.get("RELIABILITY_CRASH_ITERATIONS", "3"))
SEED = int(os.environ.get("RELIABILITY_CRASH_SEED", str(os.getpid())))


@pytest.fixture(scope="module")
def setup():
    # On the real disk (not a tmpfs): fsync and rename take real time, so
    # the kills have a window to land in.
    with tempfile.TemporaryDirectory(prefix="accelcal-crash.", dir="/var/tmp") as d:
        os.chmod(d, 0o755)
        with PrivateBus(d) as bus:
            daemon = Accelcald(bus, os.path.join(d, "daemon"))
            os.makedirs(daemon.directory, exist_ok=True)
            with daemon, EmuClient() as emu:
                emu.normal()
                yield bus, daemon, emu, EmuClient.truth()


def save_and_kill(bus, daemon, emu, truth, delay):
    """One session to review, then Save and SIGKILL `delay` s after the call
    left; returns (S, O of the fit, whether the reply arrived first)."""
    client = Client(bus.address)
    try:
        S, O = calibrate(client, emu, truth["gravity"])
        replied, errors = [], []
        client.wizard.Save(reply_handler=lambda: replied.append(time.monotonic()),
                           error_handler=lambda e: errors.append((time.monotonic(), e)))
        # Keep dispatching while waiting so that a reply that arrives before
        # the kill is seen as such (a reply still in the socket when the
        # kill lands counts as not seen: the check stays on the safe side).
        context = GLib.MainContext.default()
        deadline = time.monotonic() + delay
        while time.monotonic() < deadline:
            context.iteration(False)
        daemon.process.send_signal(signal.SIGKILL)
        daemon.process.wait(timeout=20)
        while context.pending():
            context.iteration(False)
        acked_before_kill = bool(replied) and replied[0] <= deadline
        # An error reply that came before the kill is a failed Save; after
        # it, "disconnected without replying" is the kill itself.
        return S, O, acked_before_kill, [e for when, e in errors if when <= deadline]
    finally:
        client.close()


def write_report(figures):
    # After every iteration: a long run that fails still leaves its figures.
    report = os.environ.get("RELIABILITY_CRASH_REPORT")
    if report:
        with open(report + ".new", "w") as f:
            json.dump(figures, f)
        os.replace(report + ".new", report)


def test_sigkill_around_save_leaves_the_old_or_the_new_calibration(setup):
    bus, daemon, emu, truth = setup
    rng = random.Random(SEED)
    store = daemon.calibration
    scale = truth["scale"]

    # A first calibration, saved without a kill: the "old" of the first
    # iteration, and the time a Save takes end to end here.
    client = Client(bus.address)
    calibrate(client, emu, truth["gravity"])
    t0 = time.monotonic()
    client.wizard.Save()
    save_latency = time.monotonic() - t0
    client.close()
    store_check(store, scale)

    figures = {"iterations": 0, "old": 0, "new": 0, "acked": 0,
               "temp_files_left": 0, "save_latency_s": save_latency, "seed": SEED,
               "max_delay_s": 0.0}
    for i in range(ITERATIONS):
        with open(store, "rb") as f:
            old_text = f.read()
        old = store_check(store, scale)
        # Uniform over a window twice as long as a Save: about half the kills
        # land before the reply, spread over the write, fsync and rename.
        delay = rng.uniform(0, 2 * save_latency)
        figures["max_delay_s"] = max(figures["max_delay_s"], delay)
        S, O, acked, errors = save_and_kill(bus, daemon, emu, truth, delay)
        assert not errors, errors  # Save failed outright

        with open(store, "rb") as f:
            now_text = f.read()
        now = store_check(store, scale)  # complete and valid, whichever it is
        if now_text == old_text:
            assert now == old
            assert not acked, "Save replied before the kill, but the store has the old record"
            figures["old"] += 1
        else:
            # Not a mix: exactly what Fit() returned, bit for bit.
            assert now["S"] == S and now["O"] == O, (now, S, O)
            assert now["id"] != old["id"]
            figures["new"] += 1
        figures["acked"] += acked
        leftovers = [n for n in os.listdir(os.path.dirname(store))
                     if n != os.path.basename(store)]
        figures["temp_files_left"] = max(figures["temp_files_left"], len(leftovers))

        # The restarted daemon loads it as valid and applies it.
        restart_calibrated(daemon, bus.address, matrix=now["S"], offset=now["O"])
        figures["iterations"] += 1
        write_report(figures)

    print(json.dumps(figures))
    assert figures["iterations"] == ITERATIONS
    if ITERATIONS >= 20:
        # The kills really landed on both sides of the rename.
        assert figures["old"] > 0 and figures["new"] > 0, figures
    # Not asserted: a kill between the temporary file's link and its rename
    # leaves a hidden .calibration.conf.* that nothing removes (recorded in
    # docs/reliability.md); it never takes the place of the store.
