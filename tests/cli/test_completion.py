# SPDX-License-Identifier: LGPL-2.1-or-later
"""The bash completion and the man page know every subcommand and option
that calib-wizard's own --help lists, so neither can silently fall behind."""

import os
import re
import shlex
import subprocess

import pytest

# A cross build runs the binary through meson's exe_wrapper (qemu-user).
WIZARD = [*shlex.split(os.environ.get("MESON_EXE_WRAPPER", "")),
          os.environ.get("CALIB_WIZARD", "calib-wizard")]
ROOT = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..")
COMPLETION = os.path.join(ROOT, "tools", "completion", "calib-wizard")
MAN = os.path.join(ROOT, "docs", "man", "calib-wizard.1")
COMMANDS = ["run", "status", "show", "reset", "history", "restore", "watch", "fit", "noise",
            "check", "export", "thermal", "report"]


def options(*command):
    out = subprocess.run([*WIZARD, *command, "--help"], capture_output=True, text=True,
                         check=True).stdout
    found = set(re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", out))
    return found - {"--help", "--version"}


def test_completion_is_valid_bash():
    subprocess.run(["bash", "-n", COMPLETION], check=True)


def complete(line):
    """What bash offers for the last word of `line`, through bash-completion."""
    script = """
source /usr/share/bash-completion/bash_completion
source "$1"
COMP_LINE="$2"
COMP_POINT=${#COMP_LINE}
read -r -a COMP_WORDS <<< "$COMP_LINE"
[[ $COMP_LINE == *" " ]] && COMP_WORDS+=("")
COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
_calib_wizard calib-wizard
printf '%s\n' "${COMPREPLY[@]}"
"""
    out = subprocess.run(["bash", "-c", script, "complete", COMPLETION, line],
                         capture_output=True, text=True, check=True).stdout
    return set(out.split())


def test_completion_offers_commands_and_their_options():
    assert complete("calib-wizard ") == set(COMMANDS)
    assert complete("calib-wizard --bus x:y s") == {"show", "status"}
    assert complete("calib-wizard run --po") == {"--poses"}
    assert complete("calib-wizard run --an") == {"--any-order"}
    assert complete("calib-wizard run --poses ") == {"9", "12", "18"}
    assert "--count" in complete("calib-wizard watch --")
    assert "--poses" not in complete("calib-wizard watch --")
    assert {"-y", "-n", "--yes", "--no"} <= complete("calib-wizard run -")
    assert {"-H", "-M", "--json"} <= complete("calib-wizard -")
    assert complete("calib-wizard status --json=s") == {"--json=short"}
    assert complete("calib-wizard reset -") == {"--yes", "-y", "--help"}
    assert complete("calib-wizard h") == {"history"}
    assert complete("calib-wizard thermal --re") == {"--recording", "--resume",
                                                   "--reference-temperature"}
    assert complete("calib-wizard show --format ") == {"ardupilot", "px4", "imu_tk", "json"}


def test_completion_and_man_page_cover_the_global_options():
    completion = open(COMPLETION, encoding="utf-8").read()
    man = open(MAN, encoding="utf-8").read().replace("\\-", "-")
    for option in options() | {"-H", "-M"}:
        assert option in completion, "%s missing from the completion" % option
        assert option in man, "%s missing from the man page" % option


@pytest.mark.parametrize("command", COMMANDS)
def test_completion_and_man_page_cover_every_option(command):
    completion = open(COMPLETION, encoding="utf-8").read()
    man = open(MAN, encoding="utf-8").read().replace("\\-", "-")
    assert command in completion
    assert ".B %s" % command in man or ".BI %s" % command in man
    for option in options(command):
        assert option in completion, "%s %s missing from the completion" % (command, option)
        assert option in man, "%s %s missing from the man page" % (command, option)


def test_every_exit_code_is_documented():
    man = open(MAN, encoding="utf-8").read()
    section = man[man.index(".SH EXIT STATUS"):man.index(".SH EXAMPLES")]
    assert re.findall(r"^\.B (\d+)$", section, re.M) == [str(n) for n in range(9)]
