# SPDX-License-Identifier: LGPL-2.1-or-later
"""docs/accelcal-alerts.yml: valid for Prometheus (promtool check rules), and
firing when it should and not before (promtool test rules, on series that
stand for a board advised to recalibrate and a board whose sensor went)."""

import os
import shutil
import subprocess
import tempfile

ROOT = os.environ["ACCELCAL_SOURCE_ROOT"]
RULES = os.path.join(ROOT, "docs", "accelcal-alerts.yml")
HERE = os.path.dirname(os.path.realpath(__file__))


def promtool(*args):
    return subprocess.run(["promtool", *args], capture_output=True, text=True, timeout=60)


def test_rules_check():
    result = promtool("check", "rules", RULES)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "SUCCESS: 4 rules found" in result.stdout


def test_rules_fire_as_documented():
    with tempfile.TemporaryDirectory() as directory:
        shutil.copy(RULES, directory)
        shutil.copy(os.path.join(HERE, "alert_rules_test.yml"), directory)
        result = promtool("test", "rules", os.path.join(directory, "alert_rules_test.yml"))
        assert result.returncode == 0, result.stdout + result.stderr
