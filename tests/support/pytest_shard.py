# SPDX-License-Identifier: LGPL-2.1-or-later
"""pytest plugin: `-p pytest_shard --shard K/N` runs the K-th of N shares of
the collected tests.

The longest integration modules (bus-calibration, cli-interactive) mostly
wait on the emulated sensor's clock, and each alone took minutes.  Split
into shards, each a meson test with its own emulator, bus and daemon, they
run side by side like the others.

Test i of the collection (in collection order) belongs to shard i mod N + 1:
every test is in exactly one shard whatever is added later, consecutive
tests (often the slow parametrisations of one test) go to different shards,
and each shard keeps the module's order.  Only a module whose every test sets
up what it needs from its fixtures can be sharded: one whose tests build on
each other's results (cli-daemon) runs whole."""

import pytest


def parse_shard(text):
    """(K, N) from "K/N", with 1 <= K <= N."""
    try:
        k, n = (int(part) for part in text.split("/"))
    except ValueError:
        raise pytest.UsageError(f"--shard wants K/N, such as 2/3, not {text!r}") from None
    if not 1 <= k <= n:
        raise pytest.UsageError(f"--shard {text}: K must be between 1 and N")
    return k, n


def pytest_addoption(parser):
    parser.addoption("--shard", metavar="K/N", default=None,
                     help="run only the K-th of N shares of the collected tests")


def pytest_collection_modifyitems(config, items):
    text = config.getoption("shard")
    if text is None:
        return
    k, n = parse_shard(text)
    selected = [item for i, item in enumerate(items) if i % n == k - 1]
    deselected = [item for i, item in enumerate(items) if i % n != k - 1]
    if not selected:
        raise pytest.UsageError(f"--shard {text}: only {len(items)} tests were collected")
    config.hook.pytest_deselected(items=deselected)
    items[:] = selected
