# SPDX-License-Identifier: LGPL-2.1-or-later
"""The per-pose chart of fit and check in a real terminal (a pty from
script(1)): block characters on a UTF-8 locale, '#' otherwise, nothing when
stdout is a pipe or with --json."""

import os
import shlex
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))

import simulated_capture  # noqa: E402

WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]


def in_terminal(args, lang):
    env = {k: v for k, v in os.environ.items() if not k.startswith("LC_")}
    env.update(LANG=lang, TERM="xterm", COLUMNS="80")
    command = " ".join(shlex.quote(a) for a in WIZARD + args)
    result = subprocess.run(["script", "-qec", command, "/dev/null"], capture_output=True,
                            env=env, timeout=60, stdin=subprocess.DEVNULL)
    return result.returncode, result.stdout.decode("utf-8", "replace")


def test_fit_and_check_draw_the_chart_in_a_terminal_only():
    with tempfile.TemporaryDirectory() as directory:
        capture = os.path.join(directory, "capture.json")
        simulated_capture.write(capture, count=12)
        rc, out = in_terminal(["fit", capture], "C.UTF-8")
        assert rc == 0, out
        assert "|a| - g per pose after the fit" in out and "\u2588" in out, out
        chart = [line for line in out.splitlines() if " mg" in line and "\u2588" in line]
        assert chart and all(len(line.rstrip("\r")) <= 80 for line in chart), chart
        rc, out = in_terminal(["fit", capture], "C")
        assert rc == 0 and "|a| - g per pose after the fit" in out and "\u2588" not in out, out
        assert "##" in out, out
        piped = subprocess.run(WIZARD + ["fit", capture], capture_output=True, text=True,
                               timeout=60)
        assert piped.returncode == 0 and "per pose after the fit" not in piped.stdout
        rc, out = in_terminal(["fit", capture, "--json"], "C.UTF-8")
        assert rc == 0 and "per pose after the fit" not in out

        fitted = os.path.join(directory, "fit.json")
        with open(fitted, "w", encoding="utf-8") as f:
            f.write(subprocess.run(
                WIZARD + ["fit", capture, "--json"], capture_output=True, text=True,
                timeout=60).stdout)
        rc, out = in_terminal(["check", capture, "--calibration", fitted], "C.UTF-8")
        assert rc == 0 and "|a| - g per orientation" in out, out
