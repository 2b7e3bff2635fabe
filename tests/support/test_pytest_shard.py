# SPDX-License-Identifier: LGPL-2.1-or-later
"""The shard plugin (pytest_shard.py): every collected test runs in exactly
one of the N shards, in the module's order, and a wrong --shard is an error
that says what it wants."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
MODULE = """
import pytest

@pytest.mark.parametrize("n", range(5))
def test_p(n):
    pass

def test_a():
    pass

def test_b():
    pass
"""


def run_pytest(tmp_path, *options):
    (tmp_path / "test_sample.py").write_text(MODULE)
    env = dict(os.environ, PYTHONPATH=f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-v",
                           "-p", "pytest_shard", *options, str(tmp_path / "test_sample.py")],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)


def passed(result):
    return re.findall(r"::(\S+) PASSED", result.stdout)


def test_the_shards_cover_every_test_once_in_order(tmp_path):
    everything = passed(run_pytest(tmp_path))
    assert len(everything) == 7
    shards = [passed(run_pytest(tmp_path, "--shard", f"{k}/3")) for k in (1, 2, 3)]
    assert sorted(sum(shards, [])) == sorted(everything)
    for shard in shards:
        assert shard, shards
        assert shard == [name for name in everything if name in shard]
    # Neighbours (one test's parametrisations) are spread over the shards.
    assert shards[0][:2] == ["test_p[0]", "test_p[3]"]


@pytest.mark.parametrize("value", ["0/3", "4/3", "two/3", "1-3", "2/0"])
def test_a_wrong_shard_is_a_usage_error(tmp_path, value):
    result = run_pytest(tmp_path, "--shard", value)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "--shard" in result.stderr


def test_more_shards_than_tests_is_an_error_not_an_empty_pass(tmp_path):
    result = run_pytest(tmp_path, "--shard", "9/9")
    assert result.returncode != 0
    assert "only 7 tests were collected" in result.stdout + result.stderr
