# SPDX-License-Identifier: LGPL-2.1-or-later
"""Offset refinement is kept in the calibration history (issue 16): with
refine-offset on, a refined offset is saved as a new calibration beside the
one it refines, never over it.  ListHistory shows both (the refined one
current, method offset-refinement, S the same), the files on disk keep the
old offset, and Restore brings it back."""

import os
import time

import pytest

from accelcal_bus import hold, read_store, run_poses, wait_until
from daemon_fixtures import running_daemon

# 4, -3, 3 mg: what the rests must find and refine away.
JUMP = [4e-3 * 9.80665, -3e-3 * 9.80665, 3e-3 * 9.80665]
SIX_FACES = ([0, 0, 1], [0, -1, 0], [1, 0, 0], [0, 0, -1], [0, 1, 0], [-1, 0, 0])
REST = 3.5  # s: a rest counts from 2 s of stillness


@pytest.fixture(scope="module")
def daemon(bus, workdir):
    with running_daemon(bus, workdir, config_text="[accelcald]\nrefine-offset = true\n") as d:
        yield d


def history(client):
    entries, skipped = client.sensor.ListHistory()
    assert list(skipped) == []
    return entries


def test_a_refined_offset_is_a_new_history_entry_and_restore_undoes_it(client, emu, truth,
                                                                       daemon):
    run_poses(client, emu, truth)
    client.wizard.Fit()
    client.wizard.Save()
    first = str(client.sensor_property("CalibrationId"))
    matrix = list(client.sensor_property("Matrix"))
    offset = list(client.sensor_property("Offset"))
    assert [str(e["id"]) for e in history(client)] == [first]

    emu.offset(*JUMP)
    try:
        for _ in range(2):  # one round of the six faces usually does
            for face in SIX_FACES:
                hold(emu, face)
                time.sleep(REST)
            emu.shake(3.0)  # ends the last rest
            time.sleep(0.5)
            emu.still()
            if client.sensor_property("CalibrationId") != first:
                break
        wait_until(lambda: client.sensor_property("CalibrationId") != first,
                   "a refined calibration")
        refined = str(client.sensor_property("CalibrationId"))

        entries = history(client)
        assert [(str(e["id"]), bool(e["current"])) for e in entries] == \
            [(refined, True), (first, False)]
        new, old = entries
        assert str(new["method"]) == "offset-refinement"
        assert list(new["matrix"]) == matrix and list(old["matrix"]) == matrix
        assert list(old["offset"]) == offset  # the refined-from entry is as it was
        assert list(new["offset"]) != offset
        assert float(new["metrics"]["refined_held_out_mg"]) < \
            float(new["metrics"]["refined_before_mg"])
        # On disk: the store holds the refined one, the history both files.
        _, stored_offset, fields = read_store(daemon.calibration)
        assert fields["id"] == refined
        store_dir = os.path.dirname(daemon.calibration)
        _, kept_offset, kept = read_store(os.path.join(store_dir, "history.%s.conf" % first))
        assert kept["id"] == first and kept_offset == pytest.approx(offset, abs=1e-12)

        # Not a silent overwrite: the calibration it refined comes back.
        client.sensor.Restore(first)
        assert str(client.sensor_property("CalibrationId")) == first
        assert list(client.sensor_property("Offset")) == offset
        assert {str(e["id"]) for e in history(client)} == {first, refined}
    finally:
        emu.offset(0, 0, 0)
        emu.still()
